<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): four silver
     plates of rising roughness under four spherical lights of falling size (Veach's multiple-importance
     test), direct illumination with one emitter and one BSDF sample. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="0, 2.0, 5.0" target="0, 0.3, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><translate y="1" z="-2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="0.3"/><rotate x="1" angle="-70"/><translate y="0.10" z="1.2"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Ag"/><float name="alpha" value="0.02"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="0.3"/><rotate x="1" angle="-58"/><translate y="0.35" z="0.5"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Ag"/><float name="alpha" value="0.06"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="0.3"/><rotate x="1" angle="-46"/><translate y="0.60" z="-0.2"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Ag"/><float name="alpha" value="0.15"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="0.3"/><rotate x="1" angle="-34"/><translate y="0.85" z="-0.9"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Ag"/><float name="alpha" value="0.35"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="-1.5" y="1.8" z="-1.2"/><float name="radius" value="0.03"/>
        <emitter type="area"><rgb name="radiance" value="600, 540, 480"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-0.5" y="1.8" z="-1.2"/><float name="radius" value="0.08"/>
        <emitter type="area"><rgb name="radiance" value="90, 81, 72"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.5" y="1.8" z="-1.2"/><float name="radius" value="0.2"/>
        <emitter type="area"><rgb name="radiance" value="15, 13.5, 12"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.5" y="1.8" z="-1.2"/><float name="radius" value="0.4"/>
        <emitter type="area"><rgb name="radiance" value="4, 3.6, 3.2"/></emitter></shape>
    <emitter type="constant"><rgb name="radiance" value="0.02"/></emitter>
</scene>
