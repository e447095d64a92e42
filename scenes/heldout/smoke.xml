<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): a heterogeneous
     scattering medium (assets/smoke.vol, a 32^3 grid of soft puffs with a ragged edge; Henyey-Greenstein
     g = 0.5) over a floor, lit by a sphere light beside it and a dim sky; volumetric path tracing
     (8 bounces): delta tracking draws a 1D sample at every null collision, so the number of dimensions
     a path uses varies from path to path. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="42"/>
        <transform name="to_world"><lookat origin="0, 1.0, 2.9" target="0, 0.7, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="5"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.45"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.5" y="1.6" z="0.4"/>
        <float name="radius" value="0.18"/>
        <emitter type="area"><rgb name="radiance" value="60, 50, 40"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.08, 0.1, 0.14"/></emitter>
    <shape type="cube">
        <transform name="to_world"><scale value="0.7"/><translate y="0.75"/></transform>
        <bsdf type="null"/>
        <medium type="heterogeneous" name="interior">
            <volume type="gridvolume" name="sigma_t">
                <string name="filename" value="../assets/smoke.vol"/>
                <transform name="to_world"><translate value="-0.7, 0.05, -0.7"/><scale value="1.4"/></transform>
            </volume>
            <float name="scale" value="12"/>
            <rgb name="albedo" value="0.9, 0.88, 0.85"/>
            <phase type="hg"><float name="g" value="0.5"/></phase>
        </medium>
    </shape>
</scene>
