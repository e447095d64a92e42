<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a closed room lit by one rectangular ceiling panel, with a staircase of
     three boxes, a diffuse sphere and a glossy cube; path tracing with five bounces.  One emitter
     only: no light selection, the emitter pair samples the panel by area. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="5"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="70"/>
        <transform name="to_world"><lookat origin="1.3, 1.4, 1.5" target="-0.5, 0.5, -0.9" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.72, 0.72, 0.7"/></bsdf>
    <bsdf type="diffuse" id="block"><rgb name="reflectance" value="0.55, 0.35, 0.25"/></bsdf>
    <shape type="cube"><transform name="to_world"><scale x="1.6" y="1.1" z="1.6"/><translate y="1.1"/></transform>
        <bsdf type="twosided"><ref id="white"/></bsdf></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.6" y="0.25"/><rotate x="1" angle="90"/><translate x="-0.3" y="2.19" z="-0.2"/></transform>
        <emitter type="area"><rgb name="radiance" value="22, 20, 17"/></emitter>
    </shape>
    <shape type="cube"><transform name="to_world"><scale x="0.3" y="0.15" z="0.3"/><translate x="-0.9" y="0.15" z="-0.6"/></transform><ref id="block"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.3" y="0.3" z="0.3"/><translate x="-0.9" y="0.3" z="-1.2"/></transform><ref id="block"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="0.3" y="0.45" z="0.3"/><translate x="-0.3" y="0.45" z="-1.2"/></transform><ref id="block"/></shape>
    <shape type="sphere"><point name="center" x="0.5" y="0.35" z="0.2"/><float name="radius" value="0.35"/>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.25, 0.5, 0.3"/></bsdf></shape>
    <shape type="cube"><transform name="to_world"><scale value="0.22"/><rotate y="1" angle="30"/><translate x="0.9" y="0.22" z="-0.8"/></transform>
        <bsdf type="roughconductor"><string name="material" value="Cr"/><float name="alpha" value="0.1"/></bsdf></shape>
</scene>
