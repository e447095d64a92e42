<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): a closed room
     filled with a homogeneous scattering medium (sigma_t 0.6, albedo 0.9, Henyey-Greenstein g = 0.3), lit
     by a spot light through the haze and a small ceiling panel, with a box casting a volumetric shadow;
     volumetric path tracing (8 bounces). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="volpath"><integer name="max_depth" value="8"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world"><lookat origin="0, 1, 2.7" target="0, 0.9, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
        <ref id="haze" name="exterior"/>
    </sensor>
    <medium type="homogeneous" id="haze">
        <rgb name="albedo" value="0.9"/>
        <float name="sigma_t" value="0.6"/>
        <phase type="hg"><float name="g" value="0.3"/></phase>
    </medium>
    <bsdf type="diffuse" id="wall"><rgb name="reflectance" value="0.6, 0.58, 0.55"/></bsdf>
    <shape type="cube">
        <transform name="to_world"><scale x="1.5" y="1.1" z="3"/><translate y="1.1"/></transform>
        <bsdf type="twosided"><ref id="wall"/></bsdf>
        <ref id="haze" name="interior"/>
    </shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.25"/><rotate y="1" angle="30"/><translate x="0.3" y="0.25" z="-0.6"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.3, 0.2"/></bsdf>
        <ref id="haze" name="exterior"/>
    </shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-1.2, 2.0, -1.5" target="0.3, 0, -0.6" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="30, 27, 22"/>
        <float name="cutoff_angle" value="25"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.25"/><rotate x="1" angle="90"/><translate x="0.6" y="2.19" z="0.8"/></transform>
        <emitter type="area"><rgb name="radiance" value="12, 13, 15"/></emitter>
        <ref id="haze" name="exterior"/>
    </shape>
</scene>
