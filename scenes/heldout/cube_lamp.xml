<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a small emissive cube -- a mesh light of twelve triangles, so Mitsuba's emitter
     sampling first picks a triangle by area with the first coordinate of the emitter pair and rescales
     it (a selection among twelve inside one light) -- hanging in a closed grey room with a rough-gold
     sphere, an anisotropic principled sphere and a diffuse box.  Path tracing with five bounces: the
     room is lit mostly indirectly, and the cube's corners cast shadows with several penumbrae. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path">
        <integer name="max_depth" value="5"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world"><lookat origin="0, 1.0, 2.9" target="0, 0.8, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="wall"><rgb name="reflectance" value="0.62, 0.62, 0.6"/></bsdf>
    <!-- the room: floor, ceiling, back, left and right walls (a box of 3 x 2 x 3.2, open behind the camera) -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1.6"/><rotate x="1" angle="-90"/></transform><ref id="wall"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1.6"/><rotate x="1" angle="90"/><translate y="2"/></transform><ref id="wall"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="1"/><translate y="1" z="-1.6"/></transform><ref id="wall"/></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="1"/><rotate y="1" angle="90"/><translate x="-1.5" y="1"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.65, 0.3, 0.25"/></bsdf></shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.6" y="1"/><rotate y="1" angle="-90"/><translate x="1.5" y="1"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.25, 0.4, 0.6"/></bsdf></shape>
    <!-- the lamp: a rotated cube of side 0.24 -->
    <shape type="cube">
        <transform name="to_world"><scale value="0.12"/><rotate x="1" y="1" z="0" angle="35"/><translate x="0.15" y="1.55" z="-0.3"/></transform>
        <emitter type="area"><rgb name="radiance" value="30, 26, 20"/></emitter>
    </shape>
    <shape type="sphere"><point name="center" x="-0.6" y="0.3" z="-0.5"/><float name="radius" value="0.3"/>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.15"/></bsdf></shape>
    <shape type="sphere"><point name="center" x="0.55" y="0.28" z="0.1"/><float name="radius" value="0.28"/>
        <bsdf type="principled">
            <rgb name="base_color" value="0.2, 0.45, 0.3"/><float name="roughness" value="0.35"/>
            <float name="anisotropic" value="0.8"/><float name="metallic" value="0.3"/><float name="specular" value="0.6"/>
        </bsdf></shape>
    <shape type="cube">
        <transform name="to_world"><scale x="0.25" y="0.4" z="0.25"/><rotate y="1" angle="25"/><translate x="0.1" y="0.4" z="-1.0"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.68, 0.6"/></bsdf></shape>
</scene>
