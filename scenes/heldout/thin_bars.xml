<!-- Held out from the design of the vcsampler plugin (written after its masks, evaluated once,
     docs/rotations.md): a large rectangular area light
     (1.2 x 0.8) shining through a fence of 17 thin vertical bars (radius 0.018, 0.15 apart) and 4 thin
     rails onto a diffuse floor and a wall behind: sharp bar shadows at the fence's foot and a soft,
     striped dark band on the wall; direct illumination with one emitter and one BSDF sample, so
     the 2D emitter sample meets many thin occluders (the visible part of the light is a grid of
     strips in the sample domain). -->
<scene version="3.0.0">
    <!-- the film's reconstruction filter: box (default here), or Mitsuba's default with -D rfilter=gaussian -->
    <default name="rfilter" value="box"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world"><lookat origin="-0.8, 1.4, 2.9" target="0.05, 0.5, -0.3" up="0, 1, 0"/></transform>
        <sampler type="independent"/>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="128"/>
            <rfilter type="$rfilter"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="bar"><rgb name="reflectance" value="0.35, 0.3, 0.25"/></bsdf>
    <!-- floor and the wall behind the fence -->
    <shape type="rectangle">
        <transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.58"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale x="3" y="1.5"/><translate y="1.5" z="-0.6"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.55, 0.5, 0.45"/></bsdf>
    </shape>
    <!-- the light: front right, above, facing the fence -->
    <shape type="rectangle">
        <transform name="to_world"><scale x="0.6" y="0.4"/><lookat origin="1.3, 2.4, 2.2" target="0, 0.4, -0.4" up="0, 1, 0"/></transform>
        <emitter type="area"><rgb name="radiance" value="45, 42, 37"/></emitter>
    </shape>
    <!-- the fence -->
    <shape type="cylinder"><point name="p0" x="-1.20" y="0" z="0"/><point name="p1" x="-1.20" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-1.05" y="0" z="0"/><point name="p1" x="-1.05" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.90" y="0" z="0"/><point name="p1" x="-0.90" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.75" y="0" z="0"/><point name="p1" x="-0.75" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.60" y="0" z="0"/><point name="p1" x="-0.60" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.45" y="0" z="0"/><point name="p1" x="-0.45" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.30" y="0" z="0"/><point name="p1" x="-0.30" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="-0.15" y="0" z="0"/><point name="p1" x="-0.15" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.00" y="0" z="0"/><point name="p1" x="0.00" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.15" y="0" z="0"/><point name="p1" x="0.15" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.30" y="0" z="0"/><point name="p1" x="0.30" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.45" y="0" z="0"/><point name="p1" x="0.45" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.60" y="0" z="0"/><point name="p1" x="0.60" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.75" y="0" z="0"/><point name="p1" x="0.75" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="0.90" y="0" z="0"/><point name="p1" x="0.90" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="1.05" y="0" z="0"/><point name="p1" x="1.05" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cylinder"><point name="p0" x="1.20" y="0" z="0"/><point name="p1" x="1.20" y="1.45" z="0"/><float name="radius" value="0.018"/><ref id="bar"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="1.24" y="0.015" z="0.015"/><translate y="0.35"/></transform><ref id="bar"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="1.24" y="0.015" z="0.015"/><translate y="0.70"/></transform><ref id="bar"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="1.24" y="0.015" z="0.015"/><translate y="1.05"/></transform><ref id="bar"/></shape>
    <shape type="cube"><transform name="to_world"><scale x="1.24" y="0.015" z="0.015"/><translate y="1.40"/></transform><ref id="bar"/></shape>
</scene>
