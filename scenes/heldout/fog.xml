<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): a homogeneous
     scattering medium (Henyey-Greenstein, g = 0.4) in a box over a floor, a pillar casting a shadow
     through it, one panel light; volumetric path tracing (distance sampling, phase sampling, many 1D
     and 2D dimensions). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="volpath"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0, 1, 4" target="0, 0.6, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="5"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
    </shape>
    <shape type="cylinder">
        <point name="p0" x="0.3" y="0" z="-0.5"/><point name="p1" x="0.3" y="2" z="-0.5"/>
        <float name="radius" value="0.2"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.6, 0.5"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate x="-1.2" y="2.5" z="-0.8"/></transform>
        <emitter type="area"><rgb name="radiance" value="60, 55, 50"/></emitter>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale x="2.5" y="1.2" z="2.5"/><translate y="1.2"/></transform>
        <bsdf type="null"/>
        <medium type="homogeneous" name="interior">
            <rgb name="albedo" value="0.8"/>
            <float name="sigma_t" value="0.35"/>
            <phase type="hg"><float name="g" value="0.4"/></phase>
        </medium>
    </shape>
</scene>
