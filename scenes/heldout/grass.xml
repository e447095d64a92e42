<!-- Held out from the design of the vcsampler plugin (evaluated once, docs/rotations.md): a patch of 900
     thin grass blades (assets/grass.ply, a few millimetres wide: far below a pixel at 64 px) seen at a
     low angle against a bright sky, under a sun and the sky; path tracing (3 bounces).  Coverage that
     changes from pixel to pixel (the film pair on sub-pixel geometry), and shadow rays to the sun and
     the sky that the blades block at random. -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="path"><integer name="max_depth" value="4"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 0.32, 1.9" target="0, 0.14, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="../assets/grass.ply"/>
        <boolean name="face_normals" value="true"/>
        <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.25, 0.55, 0.12"/></bsdf></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="6"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.3, 0.22, 0.12"/></bsdf>
    </shape>
    <emitter type="directional">
        <vector name="direction" x="0.5" y="-0.6" z="-0.4"/>
        <rgb name="irradiance" value="3.0, 2.8, 2.5"/>
    </emitter>
    <emitter type="constant"><rgb name="radiance" value="0.5, 0.6, 0.8"/></emitter>
</scene>
