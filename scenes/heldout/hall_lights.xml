<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a corridor with four rectangular ceiling lights of alternating colour
     temperature, pillars along one wall and a rough-plastic floor; path tracing with four bounces:
     light selection among four in every emitter pair, long glossy reflections of the lights on the
     floor and the pillars' shadows. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="4"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="60"/>
        <transform name="to_world"><lookat origin="0.3, 1.2, 3.6" target="-0.1, 0.9, -2" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="wall"><rgb name="reflectance" value="0.6, 0.6, 0.6"/></bsdf>
    <bsdf type="diffuse" id="pillar"><rgb name="reflectance" value="0.5, 0.45, 0.4"/></bsdf>
    <!-- floor, ceiling, left and right walls, end wall -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.2" y="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.25, 0.22, 0.2"/><float name="alpha" value="0.08"/></bsdf>
    </shape>
    <shape type="rectangle"><transform name="to_world"><scale x="1.2" y="4"/><rotate x="1" angle="90"/><translate y="2.2"/></transform><ref id="wall"/></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="4" y="1.1"/><rotate y="1" angle="90"/><translate x="-1.2" y="1.1"/></transform><ref id="wall"/></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="4" y="1.1"/><rotate y="1" angle="-90"/><translate x="1.2" y="1.1"/></transform><ref id="wall"/></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="1.2" y="1.1"/><translate y="1.1" z="-4"/></transform><ref id="wall"/></shape>
    <!-- the lights -->
    <shape type="rectangle"><transform name="to_world"><scale x="0.5" y="0.15"/><rotate x="1" angle="90"/><translate y="2.19" z="1.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="20, 17, 12"/></emitter></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="0.5" y="0.15"/><rotate x="1" angle="90"/><translate y="2.19" z="-0.1"/></transform>
        <emitter type="area"><rgb name="radiance" value="14, 17, 22"/></emitter></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="0.5" y="0.15"/><rotate x="1" angle="90"/><translate y="2.19" z="-1.7"/></transform>
        <emitter type="area"><rgb name="radiance" value="20, 17, 12"/></emitter></shape>
    <shape type="rectangle"><transform name="to_world"><scale x="0.5" y="0.15"/><rotate x="1" angle="90"/><translate y="2.19" z="-3.3"/></transform>
        <emitter type="area"><rgb name="radiance" value="14, 17, 22"/></emitter></shape>
    <!-- pillars along the left wall -->
    <shape type="cylinder"><point name="p0" x="-0.9" y="0" z="0.8"/><point name="p1" x="-0.9" y="2.2" z="0.8"/><float name="radius" value="0.08"/><ref id="pillar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.9" y="0" z="-0.8"/><point name="p1" x="-0.9" y="2.2" z="-0.8"/><float name="radius" value="0.08"/><ref id="pillar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.9" y="0" z="-2.4"/><point name="p1" x="-0.9" y="2.2" z="-2.4"/><float name="radius" value="0.08"/><ref id="pillar"/></shape>
    <shape type="sphere"><point name="center" x="0.5" y="0.3" z="-1.0"/><float name="radius" value="0.3"/>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.15"/></bsdf></shape>
</scene>
