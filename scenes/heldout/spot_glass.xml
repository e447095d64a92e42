<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a rough-glass sphere and a rough-gold
     sphere on a checkered floor before a wall, lit only by a spot light and a point light (delta
     lights: the emitter sample only selects one of the two); path tracing with five bounces, so the
     caustic of the spot light through the glass, the dielectric's reflect/refract lobe choice (a 1D
     sample) and the glossy interreflections all fall in the bounce dimensions. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="6"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="38"/>
        <transform name="to_world"><lookat origin="0, 1.6, 4.2" target="0, 0.45, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <!-- floor (checkered) and back wall -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.15, 0.15, 0.17"/>
                <rgb name="color1" value="0.75, 0.72, 0.65"/>
                <transform name="to_uv"><scale x="8" y="8"/></transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="4" y="2"/><translate y="2" z="-1.8"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.55, 0.5, 0.45"/></bsdf>
    </shape>
    <shape type="sphere"><point name="center" x="-0.55" y="0.5" z="0.1"/><float name="radius" value="0.5"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
            <float name="int_ior" value="1.5"/>
        </bsdf></shape>
    <shape type="sphere"><point name="center" x="0.65" y="0.42" z="-0.35"/><float name="radius" value="0.42"/>
        <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.3"/></bsdf></shape>
    <emitter type="spot">
        <transform name="to_world"><lookat origin="-1.6, 3.2, 1.8" target="-0.3, 0, -0.3" up="0, 1, 0"/></transform>
        <rgb name="intensity" value="60, 55, 48"/>
        <float name="cutoff_angle" value="28"/>
        <float name="beam_width" value="20"/>
    </emitter>
    <emitter type="point">
        <point name="position" x="1.9" y="2.2" z="1.6"/>
        <rgb name="intensity" value="6, 7, 9"/>
    </emitter>
</scene>
