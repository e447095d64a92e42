<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): three long, thin strip lights of different colours above a smooth-ish rough
     metal floor (GGX, alpha 0.06) and three rough-plastic objects: the strips' reflections are sharp,
     elongated highlights that neighbouring pixels see at different places of the BSDF lobe.  Direct
     illumination with one emitter and one BSDF sample (MIS), so both pairs matter: light selection
     among three emitters in the emitter pair, narrow glossy lobes in the BSDF pair. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 1.0, 3.0" target="0, 0.25, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Al"/><float name="alpha" value="0.06"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><translate y="1.5" z="-1.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.3, 0.32"/></bsdf>
    </shape>
    <!-- strip lights facing down, at three heights and angles -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.4" y="0.04"/><rotate x="1" angle="90"/><rotate y="1" angle="12"/><translate x="0" y="1.6" z="-0.9"/></transform>
        <emitter type="area"><rgb name="radiance" value="40, 12, 8"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.4" y="0.04"/><rotate x="1" angle="90"/><rotate y="1" angle="-8"/><translate x="0" y="1.9" z="-0.2"/></transform>
        <emitter type="area"><rgb name="radiance" value="10, 35, 14"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.4" y="0.04"/><rotate x="1" angle="90"/><rotate y="1" angle="4"/><translate x="0" y="2.2" z="0.6"/></transform>
        <emitter type="area"><rgb name="radiance" value="10, 14, 42"/></emitter>
    </shape>
    <shape type="sphere"><point name="center" x="-0.7" y="0.3" z="-0.2"/><float name="radius" value="0.3"/>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.6, 0.6, 0.55"/><float name="alpha" value="0.1"/></bsdf></shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.22"/><rotate y="1" angle="35"/><translate x="0.1" y="0.22" z="0.3"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2, 0.35, 0.6"/><float name="alpha" value="0.2"/></bsdf>
    </shape>
    <shape type="cylinder"><point name="p0" x="0.75" y="0" z="-0.4"/><point name="p1" x="0.75" y="0.7" z="-0.4"/><float name="radius" value="0.12"/>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.6, 0.3, 0.15"/><float name="alpha" value="0.05"/></bsdf></shape>
</scene>
