<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a yard of posts and crates at dusk under a spot light (a delta emitter), a small
     warm sphere lamp and a dim constant sky, so the emitter pair selects among three lights of which
     one casts hard shadows and one soft ones.  Path tracing with four bounces over rough-plastic and
     diffuse surfaces. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world"><lookat origin="0, 1.7, 3.0" target="0, 0.2, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-1.2, 2.6, 0.8" target="0.2, 0, -0.2" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="14, 13, 11"/><float name="cutoff_angle" value="40"/><float name="beam_width" value="30"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.05, 0.07, 0.12"/></emitter>
    <shape type="sphere"><point name="center" x="1.1" y="0.9" z="-0.6"/><float name="radius" value="0.12"/>
        <emitter type="area"><rgb name="radiance" value="25, 16, 8"/></emitter></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.45, 0.42, 0.38"/><float name="alpha" value="0.35"/></bsdf></shape>
    <shape type="cylinder"><point name="p0" x="-0.6" y="0" z="-0.4"/><point name="p1" x="-0.6" y="1.0" z="-0.4"/><float name="radius" value="0.05"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.4, 0.3"/></bsdf></shape>
    <shape type="cylinder"><point name="p0" x="0.0" y="0" z="-0.8"/><point name="p1" x="0.0" y="1.1" z="-0.8"/><float name="radius" value="0.05"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.4, 0.3"/></bsdf></shape>
    <shape type="cylinder"><point name="p0" x="0.6" y="0" z="-0.4"/><point name="p1" x="0.6" y="1.0" z="-0.4"/><float name="radius" value="0.05"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.4, 0.3"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.25" y="0.2" z="0.2"/><rotate y="1" angle="-15"/><translate x="0.2" y="0.2" z="0.3"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.6, 0.35, 0.2"/><float name="alpha" value="0.2"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.15"/><rotate y="1" angle="40"/><translate x="-0.5" y="0.15" z="0.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.65, 0.65, 0.6"/></bsdf></shape>
</scene>
