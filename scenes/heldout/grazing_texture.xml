<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a large plane with a fine
     checkerboard (256 x 256 checks, 0.16 units each) seen at a grazing angle by a perspective camera,
     under a constant sky and one rectangular area light; direct illumination with one emitter and one
     BSDF sample.  The texture changes from pixel to pixel and towards the horizon faster than the
     pixels (film-dimension aliasing: the pixel jitter carries most of the error). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world"><lookat origin="0.3, 0.8, 6" target="-0.6, -0.7, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><scale value="20"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.08, 0.09, 0.12"/>
                <rgb name="color1" value="0.8, 0.75, 0.6"/>
                <transform name="to_uv"><scale x="128" y="128"/></transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="1.5" y="0.6"/><rotate x="1" angle="90"/><translate x="1.2" y="3" z="3.5"/></transform>
        <emitter type="area"><rgb name="radiance" value="12, 11, 9.5"/></emitter>
    </shape>
    <emitter type="constant"><rgb name="radiance" value="0.25, 0.3, 0.4"/></emitter>
</scene>
