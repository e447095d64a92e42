<!-- Held out from the design of the vcsampler plugin (written after the masks, evaluated once,
     docs/rotations.md): a closed box with walls of rough copper and gold, a rough-plastic floor and a
     diffuse sphere and cube, lit by one small ceiling light; path tracing with five bounces, so most of
     the light arrives through glossy interreflections (the BSDF pairs of several bounces). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world"><lookat origin="0, 1, 3.4" target="0, 0.9, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <!-- floor, ceiling, back, left, right -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="1.2"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.5, 0.5, 0.5"/><float name="alpha" value="0.1"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="1.2"/><rotate x="1" angle="90"/><translate y="2.0"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="1.0"/><translate y="1.0" z="-1.2"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.2"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="1.0"/><rotate y="1" angle="90"/><translate x="-1.2" y="1.0"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Cu"/><float name="alpha" value="0.12"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="1.0"/><rotate y="1" angle="-90"/><translate x="1.2" y="1.0"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Al"/><float name="alpha" value="0.3"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="-0.45" y="0.4" z="-0.3"/><float name="radius" value="0.4"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.3, 0.2"/></bsdf></shape>
    <shape type="cube">
        <transform name="to_world"><scale value="0.3"/><rotate y="1" angle="25"/><translate x="0.5" y="0.3" z="0.2"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.7"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.18"/><rotate x="1" angle="90"/><translate y="1.99" z="-0.2"/></transform>
        <emitter type="area"><rgb name="radiance" value="40, 36, 30"/></emitter>
    </shape>
</scene>
