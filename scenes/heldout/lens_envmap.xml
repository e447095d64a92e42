<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a thin-lens camera (aperture radius
     0.1, focused on the middle sphere; the skyline, the far sphere and the near one blur over several
     pixels at 64 px) looking at rough-aluminium (alpha 0.1), rough-gold and diffuse spheres on a
     diffuse floor, lit only by the HDR sky of scenes/assets/sun_sky.exr (scenes/make_assets.py: clouds, a skyline,
     a small bright sun); path tracing with two bounces: the lens pair and the environment's importance
     sampling (its hierarchical warp) together. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="3"/></integrator>
    <sensor type="thinlens">
        <float name="fov" value="40"/>
        <float name="aperture_radius" value="0.1"/>
        <float name="focus_distance" value="4.1"/>
        <transform name="to_world"><lookat origin="0, 0.8, 4" target="0, 0.65, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="96"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <emitter type="envmap"><string name="filename" value="../assets/sun_sky.exr"/></emitter>
    <shape type="disk">
        <transform name="to_world"><scale value="12"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.4, 0.38, 0.35"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="0" y="0.5" z="0"/><float name="radius" value="0.5"/>
        <bsdf type="roughconductor"><string name="material" value="Al"/><float name="alpha" value="0.1"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="-1.05" y="0.3" z="1.7"/><float name="radius" value="0.3"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.75, 0.25, 0.2"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="1.5" y="0.7" z="-3"/><float name="radius" value="0.7"/>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.1"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="-1.6" y="0.45" z="-1.6"/><float name="radius" value="0.45"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.5, 0.7"/></bsdf></shape>
</scene>
