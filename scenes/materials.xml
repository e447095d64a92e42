<!-- The blob's material, included by glossy_envmap.xml ($roughness is that file's parameter). -->
<scene version="3.0.0">
    <bsdf type="roughplastic" id="blob_material">
        <string name="distribution" value="ggx"/>
        <float name="alpha" value="$roughness"/>
        <rgb name="diffuse_reflectance" value="0.15, 0.35, 0.6"/>
    </bsdf>
</scene>
