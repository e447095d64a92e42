<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): fourteen
     coloured blocks on a ground plane under the HDR sky of scenes/assets/sky.exr (scenes/make_assets.py),
     path tracing with three bounces: geometric edges everywhere, environment importance sampling. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="3"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="3, 3.5, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <emitter type="envmap"><string name="filename" value="../assets/sky.exr"/></emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="6"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.45, 0.4"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.488" z="0.15"/><rotate y="1" angle="20.3"/><translate x="0.450" y="0.488" z="1.430"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.380, 0.724, 0.203"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.334" z="0.15"/><rotate y="1" angle="27.3"/><translate x="1.156" y="0.334" z="1.069"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.367, 0.353, 0.467"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.598" z="0.15"/><rotate y="1" angle="71.3"/><translate x="0.016" y="0.598" z="0.193"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.573, 0.793, 0.329"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.122" z="0.15"/><rotate y="1" angle="3.2"/><translate x="-1.223" y="0.122" z="0.405"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.509, 0.480, 0.750"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.348" z="0.15"/><rotate y="1" angle="22.3"/><translate x="0.465" y="0.348" z="0.051"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.207, 0.315, 0.615"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.102" z="0.15"/><rotate y="1" angle="74.7"/><translate x="-1.078" y="0.102" z="-0.470"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.293, 0.361, 0.728"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.420" z="0.15"/><rotate y="1" angle="66.8"/><translate x="0.035" y="0.420" z="1.250"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.255, 0.525, 0.505"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.399" z="0.15"/><rotate y="1" angle="5.3"/><translate x="1.337" y="0.399" z="-0.499"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.433, 0.394, 0.290"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.589" z="0.15"/><rotate y="1" angle="53.1"/><translate x="1.139" y="0.589" z="-0.434"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.563, 0.583, 0.606"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.220" z="0.15"/><rotate y="1" angle="36.2"/><translate x="-1.257" y="0.220" z="-0.215"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.258, 0.781, 0.329"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.537" z="0.15"/><rotate y="1" angle="59.6"/><translate x="0.618" y="0.537" z="-0.718"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.279, 0.707, 0.767"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.173" z="0.15"/><rotate y="1" angle="17.3"/><translate x="1.454" y="0.173" z="0.251"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.757, 0.531, 0.308"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.385" z="0.15"/><rotate y="1" angle="33.9"/><translate x="1.383" y="0.385" z="0.510"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.447, 0.344, 0.223"/></bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.15" y="0.374" z="0.15"/><rotate y="1" angle="29.0"/><translate x="1.354" y="0.374" z="-0.116"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.651, 0.215, 0.423"/></bsdf>
    </shape>
</scene>
