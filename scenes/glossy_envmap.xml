<!-- A bumpy glossy blob (an OBJ mesh) on a grey floor, lit only by an HDR environment map with a sun;
     direct illumination with MIS.  The material is in materials.xml (an <include>); its roughness is
     the parameter $roughness:  vcsampler eval --quick --scene scenes/glossy_envmap.xml -D roughness=0.3 -o out/blob
     Meshes and textures: scenes/make_assets.py. -->
<scene version="3.0.0">
    <default name="roughness" value="0.15"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="35"/>
        <transform name="to_world">
            <lookat origin="0, 1.4, 4.2" target="0, 0.55, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="256"/>
            <integer name="height" value="256"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <include filename="materials.xml"/>
    <shape type="obj">
        <string name="filename" value="assets/blob.obj"/>
        <transform name="to_world">
            <scale value="0.6"/>
            <translate y="0.62"/>
        </transform>
        <ref id="blob_material"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="5"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.45"/>
        </bsdf>
    </shape>
    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
    </emitter>
</scene>
