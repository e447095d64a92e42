<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): a bright,
     dense heterogeneous cloud (assets/smoke.vol scaled up, albedo 0.97: many scattering events) seen from
     below against a blue sky, lit by a sun and the sky; volumetric path tracing (8 bounces). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, -1.6, 3.2" target="0, 0.2, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="cube">
        <bsdf type="null"/>
        <medium type="heterogeneous" name="interior">
            <volume type="gridvolume" name="sigma_t">
                <string name="filename" value="../assets/smoke.vol"/>
                <transform name="to_world"><scale value="2"/><translate value="-1, -1, -1"/></transform>
            </volume>
            <float name="scale" value="5"/>
            <rgb name="albedo" value="0.97"/>
            <phase type="hg"><float name="g" value="0.6"/></phase>
        </medium>
    </shape>
    <emitter type="directional">
        <vector name="direction" x="-0.3" y="-1" z="-0.4"/>
        <rgb name="irradiance" value="4, 3.8, 3.4"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.25, 0.4, 0.75"/></emitter>
</scene>
