<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a room lit mostly by indirect light -- a large rectangular area light outside
     a window in the left wall (the window a 0.9 x 0.7 opening between four wall panels, so the light
     reaches the room only through it) and a small, dim sphere lamp on a shelf; a rough-plastic floor,
     a diffuse table whose legs cast thin shadows, a glossy vase.  Path tracing with five bounces:
     the first bounce's emitter sample mostly hits the window frame's shadow, so the BSDF pairs of
     the first and second bounces carry most of the light (light selection among two emitters in
     every emitter pair). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="5"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="60"/>
        <transform name="to_world"><lookat origin="0.9, 1.2, 2.6" target="-0.3, 0.7, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="wall"><rgb name="reflectance" value="0.7, 0.68, 0.62"/></bsdf>
    <bsdf type="diffuse" id="wood"><rgb name="reflectance" value="0.45, 0.3, 0.18"/></bsdf>
    <!-- floor, ceiling, back wall, right wall -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1.5"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.35, 0.3, 0.25"/><float name="alpha" value="0.15"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="1.5"/><rotate x="1" angle="90"/><translate y="2.2"/></transform><ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1.1"/><translate y="1.1" z="-1.5"/></transform><ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1.1"/><rotate y="1" angle="-90"/><translate x="1.5" y="1.1"/></transform><ref id="wall"/>
    </shape>
    <!-- left wall (x = -1.5) with a window: z in [-0.45, 0.45], y in [0.8, 1.5] -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.525" y="1.1"/><rotate y="1" angle="90"/><translate x="-1.5" y="1.1" z="-0.975"/></transform><ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.525" y="1.1"/><rotate y="1" angle="90"/><translate x="-1.5" y="1.1" z="0.975"/></transform><ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.45" y="0.4"/><rotate y="1" angle="90"/><translate x="-1.5" y="0.4"/></transform><ref id="wall"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.45" y="0.35"/><rotate y="1" angle="90"/><translate x="-1.5" y="1.85"/></transform><ref id="wall"/>
    </shape>
    <!-- the window's cross bars -->
    <shape type="cube"><transform name="to_world"><scale x="0.03" y="0.35" z="0.015"/><translate x="-1.5" y="1.15"/></transform><ref id="wood"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.03" y="0.015" z="0.45"/><translate x="-1.5" y="1.15"/></transform><ref id="wood"/></shape>
    <!-- the sky light outside the window, facing in and down -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.0" y="0.8"/><lookat origin="-2.6, 2.3, 0.2" target="-1.5, 1.15, 0" up="0, 1, 0"/></transform>
        <emitter type="area"><rgb name="radiance" value="60, 64, 72"/></emitter>
    </shape>
    <!-- a small lamp on a shelf at the back wall -->
    <shape type="cube"><transform name="to_world"><scale x="0.35" y="0.02" z="0.12"/><translate x="0.6" y="1.3" z="-1.38"/></transform><ref id="wood"/></shape>
    <shape type="sphere"><point name="center" x="0.6" y="1.4" z="-1.38"/><float name="radius" value="0.06"/>
        <emitter type="area"><rgb name="radiance" value="25, 18, 9"/></emitter></shape>
    <!-- the table: top and four thin legs -->
    <shape type="cube"><transform name="to_world"><scale x="0.5" y="0.025" z="0.35"/><translate x="-0.2" y="0.7" z="-0.3"/></transform><ref id="wood"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.65" y="0" z="-0.6"/><point name="p1" x="-0.65" y="0.68" z="-0.6"/><float name="radius" value="0.025"/><ref id="wood"/></shape>
    <shape type="cylinder"><point name="p0" x="0.25" y="0" z="-0.6"/><point name="p1" x="0.25" y="0.68" z="-0.6"/><float name="radius" value="0.025"/><ref id="wood"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.65" y="0" z="0.0"/><point name="p1" x="-0.65" y="0.68" z="0.0"/><float name="radius" value="0.025"/><ref id="wood"/></shape>
    <shape type="cylinder"><point name="p0" x="0.25" y="0" z="0.0"/><point name="p1" x="0.25" y="0.68" z="0.0"/><float name="radius" value="0.025"/><ref id="wood"/></shape>
    <!-- a glossy vase on the table -->
    <shape type="sphere"><point name="center" x="-0.05" y="0.88" z="-0.35"/><float name="radius" value="0.16"/>
        <bsdf type="roughconductor"><string name="material" value="Cu"/><float name="alpha" value="0.08"/></bsdf></shape>
</scene>
