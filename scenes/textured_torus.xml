<!-- A textured torus (a PLY mesh) on a checkered floor, lit by two rectangular area lights and a dim
     constant environment; path tracing.  Meshes and textures: scenes/make_assets.py.
     vcsampler eval --quick --scene scenes/textured_torus.xml -o out/torus -->
<scene version="3.0.0">
    <default name="max_depth" value="4"/>
    <integrator type="path">
        <integer name="max_depth" value="$max_depth"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0, 2.2, 3.6" target="0, 0.1, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="16"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="320"/>
            <integer name="height" value="240"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <shape type="ply">
        <string name="filename" value="assets/torus.ply"/>
        <transform name="to_world">
            <rotate x="1" angle="20"/>
            <translate y="0.45"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/rings.png"/>
            </texture>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.2"/>
                <rgb name="color1" value="0.7"/>
                <transform name="to_uv">
                    <scale x="8" y="8"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.5" y="0.3"/>
            <rotate x="1" angle="75"/>
            <translate x="-1.4" y="2.2" z="0.6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="14, 12, 10"/>
        </emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.3" y="0.3"/>
            <rotate x="1" angle="100"/>
            <translate x="1.6" y="1.6" z="-0.4"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="6, 8, 12"/>
        </emitter>
    </shape>
    <emitter type="constant">
        <rgb name="radiance" value="0.08"/>
    </emitter>
</scene>
