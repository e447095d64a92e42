<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): an orthographic camera (no perspective, no lens) looking obliquely down on a
     field of boxes and spheres under a low sun -- a directional light, a delta emitter whose pair draws
     no position -- and a dim sky; the ground's rough-plastic surface is bump-mapped with the rings
     texture, so the shading normal changes from pixel to pixel, and the spheres are anisotropic
     principled and rough-dielectric.  Path tracing with three bounces: long hard shadows (edges the film
     alone resolves) and glossy, bump-modulated lobes in the BSDF pairs. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>
    <sensor type="orthographic">
        <transform name="to_world"><lookat origin="2.2, 2.6, 2.2" target="0, 0, 0" up="0, 1, 0"/><scale x="1.6" y="1.6"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <emitter type="directional">
        <vector name="direction" x="-0.8" y="-0.35" z="-0.45"/>
        <rgb name="irradiance" value="4.0, 3.6, 3.0"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.15, 0.18, 0.25"/></emitter>
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="bumpmap">
            <texture type="bitmap"><string name="filename" value="../assets/rings.png"/><boolean name="raw" value="true"/>
                <transform name="to_uv"><scale value="6"/></transform></texture>
            <float name="scale" value="0.6"/>
            <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.5, 0.45, 0.38"/><float name="alpha" value="0.25"/></bsdf>
        </bsdf>
    </shape>
    <shape type="cube"><transform name="to_world"><scale x="0.2" y="0.35" z="0.2"/><translate x="-0.6" y="0.35" z="0.2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.7, 0.7"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.15" y="0.15" z="0.45"/><rotate y="1" angle="30"/><translate x="0.5" y="0.15" z="-0.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.55, 0.3, 0.25"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="0.3" y="0.25" z="0.6"/><float name="radius" value="0.25"/>
        <bsdf type="principled"><rgb name="base_color" value="0.8, 0.6, 0.2"/><float name="roughness" value="0.3"/>
            <float name="anisotropic" value="0.7"/><float name="metallic" value="0.8"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="-0.2" y="0.18" z="-0.6"/><float name="radius" value="0.18"/>
        <bsdf type="roughdielectric"><float name="alpha" value="0.1"/><float name="int_ior" value="1.5"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="-0.9" y="0.12" z="-0.3"/><float name="radius" value="0.12"/>
        <bsdf type="roughconductor"><string name="material" value="Cu"/><float name="alpha" value="0.2"/></bsdf></shape>
</scene>
