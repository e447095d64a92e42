<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): two sphere lamps of different sizes and colours (a large warm one, a small
     cool one) over a diffuse floor with a rough-plastic torus-like ring of spheres and a tall
     cylinder: two overlapping families of soft shadows; direct illumination with one emitter sample
     and one BSDF sample (MIS), light selection between the two lamps in the emitter pair. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0, 2.2, 3.2" target="0, 0.2, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="roughplastic" id="ring"><rgb name="diffuse_reflectance" value="0.6, 0.45, 0.3"/><float name="alpha" value="0.2"/></bsdf>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.65, 0.65, 0.62"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="-1.1" y="1.6" z="-0.4"/><float name="radius" value="0.35"/>
        <emitter type="area"><rgb name="radiance" value="9, 7, 5"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.0" y="1.1" z="0.6"/><float name="radius" value="0.08"/>
        <emitter type="area"><rgb name="radiance" value="60, 80, 110"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.6" y="0.15" z="0"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="sphere"><point name="center" x="0.3" y="0.15" z="0.52"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="sphere"><point name="center" x="-0.3" y="0.15" z="0.52"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="sphere"><point name="center" x="-0.6" y="0.15" z="0"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="sphere"><point name="center" x="-0.3" y="0.15" z="-0.52"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="sphere"><point name="center" x="0.3" y="0.15" z="-0.52"/><float name="radius" value="0.15"/><ref id="ring"/></shape>
    <shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="0" y="0.9" z="0"/><float name="radius" value="0.1"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.4, 0.55"/></bsdf></shape>
</scene>
