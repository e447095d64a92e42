<!-- Held out from the design of the vcsampler plugin (written after the masks, evaluated once,
     docs/rotations.md): sixteen small coloured spherical lights of random size over a floor of rough
     plastic with thin occluding walls; direct illumination with one emitter and one BSDF sample: the
     emitter is chosen by a 1D sample (light selection) and sampled by a 2D one, soft shadows of many
     sizes overlap.  Generated once (seed 20261217). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 3.6, 3.6" target="0, 0.0, -0.6" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.45, 0.42, 0.38"/><float name="alpha" value="0.25"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.486" z="0.3"/><rotate y="1" angle="3.4"/><translate x="-0.673" y="0.486" z="-0.971"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.371" z="0.3"/><rotate y="1" angle="2.3"/><translate x="1.011" y="0.371" z="-0.205"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.398" z="0.3"/><rotate y="1" angle="63.6"/><translate x="0.322" y="0.398" z="-0.335"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.512" z="0.3"/><rotate y="1" angle="44.8"/><translate x="0.118" y="0.512" z="-1.378"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.287" z="0.3"/><rotate y="1" angle="48.0"/><translate x="0.261" y="0.287" z="0.662"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.453" z="0.3"/><rotate y="1" angle="50.2"/><translate x="1.984" y="0.453" z="-1.292"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.433" z="0.3"/><rotate y="1" angle="59.2"/><translate x="-0.408" y="0.433" z="-0.520"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.546" z="0.3"/><rotate y="1" angle="37.9"/><translate x="0.898" y="0.546" z="0.478"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.08" y="0.530" z="0.3"/><rotate y="1" angle="30.4"/><translate x="1.856" y="0.530" z="-1.957"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="-1.834" y="1.708" z="-1.145"/><float name="radius" value="0.056"/>
        <emitter type="area"><rgb name="radiance" value="32.48, 24.77, 40.36"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.855" y="1.042" z="0.306"/><float name="radius" value="0.074"/>
        <emitter type="area"><rgb name="radiance" value="28.39, 21.31, 37.24"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.951" y="1.792" z="-1.839"/><float name="radius" value="0.071"/>
        <emitter type="area"><rgb name="radiance" value="22.92, 22.64, 20.69"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.317" y="0.720" z="0.774"/><float name="radius" value="0.052"/>
        <emitter type="area"><rgb name="radiance" value="33.66, 71.05, 41.93"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.108" y="1.412" z="-0.471"/><float name="radius" value="0.111"/>
        <emitter type="area"><rgb name="radiance" value="11.27, 12.53, 15.41"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.052" y="1.478" z="-0.400"/><float name="radius" value="0.060"/>
        <emitter type="area"><rgb name="radiance" value="53.36, 52.44, 44.14"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-0.319" y="1.532" z="-0.628"/><float name="radius" value="0.111"/>
        <emitter type="area"><rgb name="radiance" value="16.54, 13.80, 12.15"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-0.420" y="0.910" z="-1.008"/><float name="radius" value="0.093"/>
        <emitter type="area"><rgb name="radiance" value="13.39, 17.73, 18.05"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.230" y="0.933" z="-1.610"/><float name="radius" value="0.087"/>
        <emitter type="area"><rgb name="radiance" value="11.75, 29.37, 28.65"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.118" y="1.349" z="-1.570"/><float name="radius" value="0.031"/>
        <emitter type="area"><rgb name="radiance" value="104.32, 228.73, 218.52"/></emitter></shape>
    <shape type="sphere"><point name="center" x="1.958" y="1.082" z="0.074"/><float name="radius" value="0.064"/>
        <emitter type="area"><rgb name="radiance" value="43.90, 24.65, 53.10"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.317" y="0.963" z="-1.328"/><float name="radius" value="0.074"/>
        <emitter type="area"><rgb name="radiance" value="27.74, 40.29, 22.09"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.304" y="1.460" z="0.626"/><float name="radius" value="0.046"/>
        <emitter type="area"><rgb name="radiance" value="53.87, 58.47, 82.63"/></emitter></shape>
    <shape type="sphere"><point name="center" x="0.064" y="1.363" z="-1.601"/><float name="radius" value="0.106"/>
        <emitter type="area"><rgb name="radiance" value="16.86, 8.14, 12.71"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-1.064" y="0.712" z="0.188"/><float name="radius" value="0.071"/>
        <emitter type="area"><rgb name="radiance" value="25.90, 36.00, 34.73"/></emitter></shape>
    <shape type="sphere"><point name="center" x="-1.955" y="0.711" z="-0.930"/><float name="radius" value="0.067"/>
        <emitter type="area"><rgb name="radiance" value="52.21, 47.84, 42.34"/></emitter></shape>
</scene>
