<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a corner of two walls over a floor, lit only by delta lights -- two point lights
     of different colours and a spot light -- so the first coordinate of the emitter pair selects among
     three lights and nothing else of it is used; hard shadows of a box, a cylinder and spheres cross
     the pixels.  Direct illumination with one emitter and one BSDF sample (MIS: the BSDF samples never
     hit a delta light). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="1.6, 1.5, 2.6" target="-0.1, 0.35, -0.2" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <emitter type="point"><point name="position" x="0.9" y="1.4" z="0.8"/><rgb name="intensity" value="3.0, 2.4, 1.6"/></emitter>
    <emitter type="point"><point name="position" x="-0.7" y="0.9" z="1.0"/><rgb name="intensity" value="0.8, 1.1, 1.8"/></emitter>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="0.2, 2.0, -0.4" target="-0.2, 0, 0.1" up="0, 0, 1"/></transform>
        <rgb name="intensity" value="6, 6, 5"/><float name="cutoff_angle" value="35"/><float name="beam_width" value="25"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="2"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.55, 0.5, 0.45"/><float name="alpha" value="0.3"/></bsdf></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="2" y="1.2"/><translate y="1.2" z="-1"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.62"/></bsdf></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="2" y="1.2"/><rotate y="1" angle="90"/><translate x="-1" y="1.2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.55, 0.5"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.2"/><rotate y="1" angle="20"/><translate x="-0.3" y="0.2" z="-0.3"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.5, 0.3"/></bsdf></shape>
    <shape type="cylinder"><point name="p0" x="0.35" y="0" z="-0.1"/><point name="p1" x="0.35" y="0.8" z="-0.1"/><float name="radius" value="0.06"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.35, 0.6"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="0.1" y="0.15" z="0.45"/><float name="radius" value="0.15"/>
        <bsdf type="roughconductor"><string name="material" value="Cr"/><float name="alpha" value="0.2"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="-0.55" y="0.1" z="0.35"/><float name="radius" value="0.1"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.8, 0.8"/></bsdf></shape>
</scene>
