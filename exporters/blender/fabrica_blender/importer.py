# Reads a Fabrica bundle (docs/export-blender.md) and builds it in a Blender scene. Everything in
# the manifest is data: names become Blender names and nothing else, file names must be plain
# names inside the bundle, arrays are loaded with numpy.load(allow_pickle=False).
#
# Only API present in Blender 3.4 and in 4.x is used; where the two differ (node group sockets)
# both are handled. docs/export-blender.md lists what was checked.

import json
import math
import os
import time

import bpy
import numpy as np
from mathutils import Matrix, Vector

FORMAT = "fabrica-blender-bundle"
VERSION = 2  # 2: polygon objects ("faces", "edges")
PASSES = ("occluder", "silhouette", "halftone")
ROLES = {"": "Objects", "focus": "Focus", "context": "Context", "container": "Container"}
DISK_VERTICES = 24
# The flattened pen of a thin silhouette disk (disk_group()): its faces in rings of a tenth of
# the radius, flat within 0.9 of it.
PEN_FILL_SEGMENTS = 10
PEN_BEVEL = 0.9


class BundleError(Exception):
    """A bundle that cannot be imported: the message names the file and the problem."""


# -- reading ----------------------------------------------------------------------------------


def _fail(path, message):
    raise BundleError("%s: %s" % (path, message))


def _number(path, where, value, lo=-math.inf, hi=math.inf):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (lo <= value <= hi):
        _fail(path, "%s must be a number in [%g, %g], not %r" % (where, lo, hi, value))
    return float(value)


def _vector(path, where, value, n=3):
    if not isinstance(value, list) or len(value) != n:
        _fail(path, "%s must be a list of %d numbers" % (where, n))
    return [_number(path, "%s[%d]" % (where, i), v) for i, v in enumerate(value)]


def read_manifest(folder):
    path = os.path.join(folder, "manifest.json")
    try:
        with open(path, encoding="utf-8") as f:
            m = json.load(f)
    except FileNotFoundError:
        _fail(path, "not found (is this a bundle written by 'fabrica export blender'?)")
    except OSError as e:
        _fail(path, "cannot read (%s)" % e.strerror)
    except json.JSONDecodeError as e:
        _fail("%s:%d:%d" % (path, e.lineno, e.colno), e.msg)
    except UnicodeDecodeError:
        _fail(path, "not UTF-8 text")
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        _fail(path, "not a Fabrica bundle (\"format\" is not \"%s\")" % FORMAT)
    if m.get("version") != VERSION:
        _fail(path, "bundle version %r; this add-on reads version %d" % (m.get("version"), VERSION))
    image = m.get("image")
    if not isinstance(image, dict):
        _fail(path, "\"image\" is missing")
    for k in ("width", "height"):
        if not isinstance(image.get(k), int) or not 1 <= image[k] <= 65536:
            _fail(path, "image.%s must be a whole number of pixels in [1, 65536]" % k)
    _vector(path, "image.background", image.get("background"), 4)
    cam = m.get("camera")
    if not isinstance(cam, dict) or cam.get("projection") not in ("perspective", "orthographic"):
        _fail(path, "camera.projection must be \"perspective\" or \"orthographic\"")
    for k in ("eye", "forward", "right", "up"):
        _vector(path, "camera." + k, cam.get(k))
    _number(path, "camera.fov_deg", cam.get("fov_deg"), 1e-3, 179.9)
    _number(path, "camera.height_mm", cam.get("height_mm"), 1e-9)
    light = m.get("light")
    if not isinstance(light, dict):
        _fail(path, "\"light\" is missing")
    _vector(path, "light.direction", light.get("direction"))
    objects = m.get("objects")
    if not isinstance(objects, list):
        _fail(path, "\"objects\" must be a list")
    for i, o in enumerate(objects):
        where = "objects[%d]" % i
        if not isinstance(o, dict) or not isinstance(o.get("name"), str):
            _fail(path, where + ".name must be a string")
        if o.get("role", "") not in ROLES:
            _fail(path, "%s.role %r is not one of focus, context, container" % (where, o.get("role")))
        if not isinstance(o.get("passes"), list):
            _fail(path, where + ".passes must be a list")
        for j, p in enumerate(o["passes"]):
            pw = "%s.passes[%d]" % (where, j)
            if not isinstance(p, dict) or p.get("pass") not in PASSES:
                _fail(path, pw + ".pass must be occluder, silhouette or halftone")
            if not isinstance(p.get("count"), int) or p["count"] < 0:
                _fail(path, pw + ".count must be a whole number")
            arrays = p.get("arrays")
            need = ["centre", "normal", "radius", "colour"] + (["pen"] if p["pass"] == "silhouette" else [])
            if not isinstance(arrays, dict) or any(not isinstance(arrays.get(k), str) for k in need):
                _fail(path, "%s.arrays must name %s" % (pw, ", ".join(need)))
            for k in need:
                _file_name(path, "%s.arrays.%s" % (pw, k), arrays[k])
            if p["pass"] == "silhouette" and "pen_depth" in arrays:
                _file_name(path, pw + ".arrays.pen_depth", arrays["pen_depth"])
        faces = o.get("faces")
        if faces is not None:
            fw = where + ".faces"
            for k in ("vertices", "triangles"):
                if not isinstance(faces, dict) or not isinstance(faces.get(k), int) or faces[k] < 0:
                    _fail(path, "%s.%s must be a whole number" % (fw, k))
            arrays = faces.get("arrays")
            if not isinstance(arrays, dict):
                _fail(path, fw + ".arrays must name position, colour, triangles")
            for k in ("position", "colour", "triangles"):
                _file_name(path, "%s.arrays.%s" % (fw, k), arrays.get(k))
        edges = o.get("edges")
        if edges is not None:
            ew = where + ".edges"
            if not isinstance(edges, dict) or not isinstance(edges.get("count"), int) or edges["count"] < 0:
                _fail(path, ew + ".count must be a whole number")
            _vector(path, ew + ".colour", edges.get("colour"), 4)
            if edges["count"] > 0:
                arrays = edges.get("arrays")
                if not isinstance(arrays, dict):
                    _fail(path, ew + ".arrays must name a, b, pen")
                for k in ("a", "b", "pen"):
                    _file_name(path, "%s.arrays.%s" % (ew, k), arrays.get(k))
    return m


def _file_name(path, where, name):
    if not isinstance(name, str) or os.path.basename(name) != name or name.startswith(".") or not name.endswith(".npy"):
        _fail(path, "%s: %r is not a .npy file name inside the bundle" % (where, name))


def _array(folder, name, count, columns, dtype=np.float32):
    path = os.path.join(folder, name)
    try:
        a = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        _fail(path, "not found (the bundle is incomplete)")
    except (OSError, ValueError) as e:
        _fail(path, "not a NumPy array file (%s)" % e)
    shape = (count,) if columns == 1 else (count, columns)
    if a.dtype != dtype or a.shape != shape:
        _fail(path, "holds %s %s; the manifest says %s %s" % (a.dtype, a.shape, np.dtype(dtype).name, shape))
    if not np.all(np.isfinite(a)):
        _fail(path, "holds a value that is not a finite number")
    return a


def srgb_to_linear(c):
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def euler_to(normal):
    """XYZ Euler angles (N x 3) of the rotations that take +Z to each unit normal (N x 3)."""
    n = normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
    e = np.zeros_like(n)
    e[:, 0] = -np.arcsin(np.clip(n[:, 1], -1.0, 1.0))
    e[:, 1] = np.arctan2(n[:, 0], n[:, 2])
    return e


# -- building ---------------------------------------------------------------------------------


def _output(node, name):
    """The available output socket called `name` (Blender 3.x keeps one per data type)."""
    for s in node.outputs:
        if s.name == name and s.enabled:
            return s
    return node.outputs[name]


def _named_attribute(nodes, name, data_type):
    n = nodes.new("GeometryNodeInputNamedAttribute")
    n.data_type = data_type
    n.inputs["Name"].default_value = name
    return _output(n, "Attribute")


def _group_sockets(group):
    if hasattr(group, "interface"):  # Blender 4.0 and later
        group.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
        group.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    else:  # Blender 3.x
        group.inputs.new("NodeSocketGeometry", "Geometry")
        group.outputs.new("NodeSocketGeometry", "Geometry")


def disk_group(material, pen):
    """Geometry Nodes: one disk mesh instanced on every point, turned to the disk_rotation
    attribute (+Z to the normal), scaled by disk_radius, with the material. Silhouette disks
    (pen) are flat cylinders `disk_pen` mm wider and `disk_pen_depth` mm thick each side: the
    silhouette line keeps Fabrica's width where a disk is seen edge-on, and is as wide as
    glrender's across a disk seen at any angle; a disk whose ellipse is thinner than the pen
    (disk_pen_shape 1) gets the cylinder with its faces flattened inside the rim."""
    name = "Fabrica silhouette disks" if pen else "Fabrica disks"
    g = bpy.data.node_groups.new(name, "GeometryNodeTree")
    _group_sockets(g)
    nodes, links = g.nodes, g.links
    gin = nodes.new("NodeGroupInput")
    gout = nodes.new("NodeGroupOutput")
    def disk(kind):
        n = nodes.new(kind)
        n.fill_type = "NGON"
        n.inputs["Vertices"].default_value = DISK_VERTICES
        n.inputs["Radius"].default_value = 1.0
        if kind == "GeometryNodeMeshCylinder":
            n.inputs["Depth"].default_value = 2.0
        return n

    shape = disk("GeometryNodeMeshCylinder" if pen else "GeometryNodeMeshCircle")
    inst = nodes.new("GeometryNodeInstanceOnPoints")
    radius = _named_attribute(nodes, "disk_radius", "FLOAT")
    scale = nodes.new("ShaderNodeCombineXYZ")
    if pen:
        thickness = _named_attribute(nodes, "disk_pen_depth", "FLOAT")
        wide = nodes.new("ShaderNodeMath")
        wide.operation = "ADD"
        links.new(radius, wide.inputs[0])
        links.new(_named_attribute(nodes, "disk_pen", "FLOAT"), wide.inputs[1])
        links.new(wide.outputs["Value"], scale.inputs["X"])
        links.new(wide.outputs["Value"], scale.inputs["Y"])
        links.new(thickness, scale.inputs["Z"])
    else:
        links.new(radius, scale.inputs["X"])
        links.new(radius, scale.inputs["Y"])
        scale.inputs["Z"].default_value = 1.0
    links.new(gin.outputs[0], inst.inputs["Points"])
    if pen:
        # Two pens, picked per disk by disk_pen_shape. 0: the cylinder. 1, for a disk whose
        # ellipse is thinner than the pen, where glrender gives the whole pen the depth of the
        # disk's point nearest the eye: the cylinder's faces flattened onto the disk's plane
        # inside PEN_BEVEL of its radius and bevelled out to the rim, so that the rim, which
        # holds that point, alone keeps the pen's thickness (the AAL brain scene's ink 0.942 ->
        # 0.953; flattening every disk's took the sphere's from 0.954 to 0.942).
        bevelled = disk("GeometryNodeMeshCylinder")
        bevelled.inputs["Fill Segments"].default_value = PEN_FILL_SEGMENTS
        pos = nodes.new("GeometryNodeInputPosition")
        xyz = nodes.new("ShaderNodeSeparateXYZ")
        links.new(pos.outputs["Position"], xyz.inputs[0])
        plane = nodes.new("ShaderNodeCombineXYZ")
        links.new(xyz.outputs["X"], plane.inputs["X"])
        links.new(xyz.outputs["Y"], plane.inputs["Y"])
        rho = nodes.new("ShaderNodeVectorMath")
        rho.operation = "LENGTH"
        links.new(plane.outputs["Vector"], rho.inputs[0])
        ramp = nodes.new("ShaderNodeMapRange")
        ramp.clamp = True
        ramp.inputs["From Min"].default_value = PEN_BEVEL
        ramp.inputs["From Max"].default_value = 1.0
        ramp.inputs["To Min"].default_value = 0.0
        ramp.inputs["To Max"].default_value = 1.0
        links.new(rho.outputs["Value"], ramp.inputs["Value"])
        z = nodes.new("ShaderNodeMath")
        z.operation = "MULTIPLY"
        links.new(xyz.outputs["Z"], z.inputs[0])
        links.new(ramp.outputs["Result"], z.inputs[1])
        moved = nodes.new("ShaderNodeCombineXYZ")
        links.new(xyz.outputs["X"], moved.inputs["X"])
        links.new(xyz.outputs["Y"], moved.inputs["Y"])
        links.new(z.outputs["Value"], moved.inputs["Z"])
        setpos = nodes.new("GeometryNodeSetPosition")
        links.new(bevelled.outputs["Mesh"], setpos.inputs["Geometry"])
        links.new(moved.outputs["Vector"], setpos.inputs["Position"])
        both = nodes.new("GeometryNodeGeometryToInstance")
        links.new(shape.outputs["Mesh"], both.inputs[0])
        links.new(setpos.outputs["Geometry"], both.inputs[0])
        links.new(both.outputs[0], inst.inputs["Instance"])
        inst.inputs["Pick Instance"].default_value = True
        links.new(_named_attribute(nodes, "disk_pen_shape", "INT"), inst.inputs["Instance Index"])
    else:
        links.new(shape.outputs["Mesh"], inst.inputs["Instance"])
    links.new(_named_attribute(nodes, "disk_rotation", "FLOAT_VECTOR"), inst.inputs["Rotation"])
    links.new(scale.outputs["Vector"], inst.inputs["Scale"])
    setmat = nodes.new("GeometryNodeSetMaterial")
    setmat.inputs["Material"].default_value = material
    links.new(inst.outputs["Instances"], setmat.inputs["Geometry"])
    links.new(setmat.outputs["Geometry"], gout.inputs[0])
    for i, n in enumerate((gin, shape, inst, setmat, gout)):
        n.location = (250 * i, 0)
    return g


def _attribute_material(name, attribute_type, attribute_name):
    """Emission of a colour attribute (linear RGB, straight alpha), mixed with a holdout by
    alpha, as flat_material() is; `attribute_type` "GEOMETRY" reads the mesh's own attribute."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = attribute_type
    attr.attribute_name = attribute_name
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.inputs["Strength"].default_value = 1.0
    hold = nt.nodes.new("ShaderNodeHoldout")
    mix = nt.nodes.new("ShaderNodeMixShader")
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(attr.outputs["Color"], emit.inputs["Color"])
    nt.links.new(attr.outputs["Alpha"], mix.inputs[0])
    nt.links.new(hold.outputs[0], mix.inputs[1])
    nt.links.new(emit.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])
    for i, n in enumerate((attr, emit, mix, out)):
        n.location = (250 * i, 0)
    hold.location = (250, -200)
    return mat


def flat_material():
    """Emission of each disk's colour (disk_colour, linear RGB and straight alpha, read from the
    instancer), mixed with a holdout by alpha: a translucent disk covers what lies behind it in
    its own view layer and lets the compositor blend it, as glrender does."""
    return _attribute_material("Fabrica flat", "INSTANCER", "disk_colour")


def _point_object(name, arrays, pen, collection, group):
    count = len(arrays["radius"])
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(count)
    mesh.vertices.foreach_set("co", arrays["centre"].ravel())

    def attribute(attr_name, kind, key, values):
        a = mesh.attributes.new(attr_name, kind, "POINT")
        a.data.foreach_set(key, np.ascontiguousarray(values, dtype=np.float32).ravel())

    attribute("disk_normal", "FLOAT_VECTOR", "vector", arrays["normal"])
    attribute("disk_rotation", "FLOAT_VECTOR", "vector", euler_to(arrays["normal"]))
    attribute("disk_radius", "FLOAT", "value", arrays["radius"])
    colour = arrays["colour"].copy()
    colour[:, :3] = srgb_to_linear(colour[:, :3])
    colour[:, 3] = np.clip(colour[:, 3], 0.0, 1.0)
    attribute("disk_colour", "FLOAT_COLOR", "color", colour)
    if pen:
        attribute("disk_pen", "FLOAT", "value", arrays["pen"])
        attribute("disk_pen_depth", "FLOAT", "value", arrays["pen_depth"])
        # Which pen (disk_group()): 1 where the disk's ellipse is thinner than the pen, r cos t <
        # pen, cos t from the thickness pen tan(t / 2); 0 elsewhere.
        tau = np.divide(arrays["pen_depth"], arrays["pen"], out=np.ones_like(arrays["pen"]), where=arrays["pen"] > 0)
        cos_t = (1 - tau * tau) / (1 + tau * tau)
        thin = (arrays["radius"] * cos_t < arrays["pen"]).astype(np.int32)
        a = mesh.attributes.new("disk_pen_shape", "INT", "POINT")
        a.data.foreach_set("value", thin)
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    mod = obj.modifiers.new("Fabrica disks", "NODES")
    mod.node_group = group
    return obj


def _linear_colours(colour):
    c = np.array(colour, dtype=np.float32).reshape(-1, 4)
    c[:, :3] = srgb_to_linear(c[:, :3])
    c[:, 3] = np.clip(c[:, 3], 0.0, 1.0)
    return c


def _faces_object(name, faces, collection, material):
    """A polygon object's faces: a mesh with a colour per vertex ("fabrica_colour", linear),
    which Cycles interpolates across each face."""
    position, colour, triangles = faces["position"], faces["colour"], faces["triangles"]
    v, t = len(position), len(triangles)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(v)
    mesh.vertices.foreach_set("co", position.ravel())
    mesh.loops.add(3 * t)
    mesh.loops.foreach_set("vertex_index", triangles.ravel())
    mesh.polygons.add(t)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 3 * t, 3, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(t, 3, dtype=np.int32))
    a = mesh.attributes.new("fabrica_colour", "FLOAT_COLOR", "POINT")
    a.data.foreach_set("color", _linear_colours(colour).ravel())
    mesh.update()
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def _edges_object(name, edges, colour, collection):
    """A polygon object's visible silhouette pieces: one two-point poly spline each, a round
    tube whose radius is the line's width in mm there (bevel depth 1 x the points' radii)."""
    curve = bpy.data.curves.new(name, "CURVE")
    curve.dimensions = "3D"
    curve.fill_mode = "FULL"
    curve.bevel_depth = 1.0
    curve.bevel_resolution = 2
    a, b, pen = edges["a"], edges["b"], edges["pen"]
    for k in range(len(pen)):
        spline = curve.splines.new("POLY")
        spline.points.add(1)
        spline.points[0].co = (float(a[k, 0]), float(a[k, 1]), float(a[k, 2]), 1.0)
        spline.points[1].co = (float(b[k, 0]), float(b[k, 1]), float(b[k, 2]), 1.0)
        spline.points[0].radius = spline.points[1].radius = float(pen[k])
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    emit = nt.nodes.new("ShaderNodeEmission")
    lin = _linear_colours(colour)[0]
    emit.inputs["Color"].default_value = (float(lin[0]), float(lin[1]), float(lin[2]), 1.0)
    emit.inputs["Strength"].default_value = 1.0
    hold = nt.nodes.new("ShaderNodeHoldout")
    mix = nt.nodes.new("ShaderNodeMixShader")
    mix.inputs[0].default_value = float(lin[3])
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(hold.outputs[0], mix.inputs[1])
    nt.links.new(emit.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])
    curve.materials.append(mat)
    obj = bpy.data.objects.new(name, curve)
    collection.objects.link(obj)
    return obj


def _camera(m, bounds):
    c = m["camera"]
    data = bpy.data.cameras.new("Fabrica camera")
    data.sensor_fit = "VERTICAL"
    data.sensor_height = 24.0
    if c["projection"] == "perspective":
        data.type = "PERSP"
        data.lens = 0.5 * data.sensor_height / math.tan(math.radians(c["fov_deg"]) / 2)
    else:
        data.type = "ORTHO"
        data.ortho_scale = c["height_mm"]  # the sensor fit's side: the height
    eye, fwd, right, up = (Vector(c[k]) for k in ("eye", "forward", "right", "up"))
    cam = bpy.data.objects.new("Fabrica camera", data)
    cam.matrix_world = Matrix(
        ((right.x, up.x, -fwd.x, eye.x), (right.y, up.y, -fwd.y, eye.y), (right.z, up.z, -fwd.z, eye.z), (0, 0, 0, 1))
    )
    # Clipping from the disks' bounds: nothing of the illustration is cut.
    near, far = 1e-3, 1e6
    if bounds:
        lo, hi = bounds
        depths = [(Vector((x, y, z)) - eye).dot(fwd) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        far = max(max(depths) * 1.01, 1.0)
        near = max(min(depths) * 0.99, far * 1e-5)
        if c["projection"] == "orthographic":
            cam.matrix_world.translation = eye + fwd * min(0.0, min(depths) - 1.0)
            near, far = 1e-3, far - min(0.0, min(depths) - 1.0) + 1.0
    data.clip_start, data.clip_end = near, far
    return cam


def _sun(m):
    d = Vector(m["light"]["direction"]).normalized()
    data = bpy.data.lights.new("Fabrica light", "SUN")
    sun = bpy.data.objects.new("Fabrica light", data)
    e = euler_to(np.array([[d.x, d.y, d.z]], dtype=np.float64))[0]  # its +Z toward the light
    sun.rotation_euler = (float(e[0]), float(e[1]), 0.0)
    return sun


def _render_settings(scene, m, samples):
    image = m["image"]
    r = scene.render
    r.resolution_x, r.resolution_y = image["width"], image["height"]
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.film_transparent = True  # the compositor puts the background in
    r.dither_intensity = 0.0
    r.image_settings.file_format = "PNG"
    r.image_settings.color_mode = "RGBA"
    r.image_settings.color_depth = "8"
    r.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = samples
    cy.use_adaptive_sampling = False
    cy.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    cy.pixel_filter_type = "BOX"  # coverage within the pixel, like glrender's multisampling
    cy.filter_width = 1.0
    cy.max_bounces = 0  # flat emission: camera rays only
    cy.transparent_max_bounces = 8
    cy.seed = 0
    # Flat colours come out exactly as the scene gave them.
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.display_settings.display_device = "sRGB"
    scene.unit_settings.system = "METRIC"
    scene.unit_settings.scale_length = 0.001
    scene.unit_settings.length_unit = "MILLIMETERS"


def _layer_collection(root, collection):
    if root.collection == collection:
        return root
    for child in root.children:
        found = _layer_collection(child, collection)
        if found:
            return found
    return None


def _compositor(scene, m, opaque_layer, opaque, translucent):
    """View layers and a compositor tree that draw as glrender does: the background, the opaque
    objects over it, then each translucent object over that in Fabrica's order, each showing its
    nearest surface only, hidden behind the opaque objects and the translucent ones drawn
    before it."""
    for c, _ in translucent:
        _layer_collection(opaque_layer.layer_collection, c).exclude = True
    layers = [opaque_layer]
    for i, (coll, name) in enumerate(translucent):
        vl = scene.view_layers.new("Fabrica %02d %s" % (i + 1, name))
        for j, (other, _) in enumerate(translucent):
            lc = _layer_collection(vl.layer_collection, other)
            if j < i:
                lc.holdout = True
            elif j > i:
                lc.exclude = True
        for c in opaque:
            _layer_collection(vl.layer_collection, c).holdout = True
        layers.append(vl)
    scene.use_nodes = True
    tree = scene.node_tree
    tree.nodes.clear()
    nodes, links = tree.nodes, tree.links
    x = [0]

    def place(node, y=0):
        x[0] += 220
        node.location = (x[0], y)
        return node

    def convert(socket, source, target):
        node = place(nodes.new("CompositorNodeConvertColorSpace"))
        for attr, space in (("from_color_space", source), ("to_color_space", target)):
            names = [space] if space == "sRGB" else ["Linear", "Linear Rec.709"]  # 3.x, 4.x
            for name in names:
                try:
                    setattr(node, attr, name)
                    break
                except TypeError:
                    continue
        links.new(socket, node.inputs[0])
        return node.outputs[0]

    def over(background, foreground, straight):
        node = place(nodes.new("CompositorNodeAlphaOver"))
        node.use_premultiply = straight
        links.new(background, node.inputs[1])
        links.new(foreground, node.inputs[2])
        return node.outputs[0]

    def render_layer(vl, i):
        rl = nodes.new("CompositorNodeRLayers")
        rl.layer = vl.name
        rl.location = (0, -300 * (i + 1))
        return rl.outputs["Image"]

    bg = place(nodes.new("CompositorNodeRGB"), 200)
    colour = m["image"]["background"]
    lin = srgb_to_linear(np.array(colour[:3], dtype=np.float32))
    a = float(colour[3])
    bg.outputs[0].default_value = (float(lin[0]) * a, float(lin[1]) * a, float(lin[2]) * a, a)
    # The opaque objects over the background, as Cycles anti-aliases: in linear light.
    current = over(bg.outputs[0], render_layer(layers[0], 0), False)
    if len(layers) > 1:
        # Translucent objects blend as glrender's framebuffer does, on sRGB-encoded values:
        # each layer's colour made straight and encoded, laid over by its alpha, and the sum
        # decoded again for the Standard view transform to encode exactly.
        current = convert(current, "Linear", "sRGB")
        for i, vl in enumerate(layers[1:], 1):
            key = place(nodes.new("CompositorNodePremulKey"), -300)
            key.mapping = "PREMUL_TO_STRAIGHT"
            links.new(render_layer(vl, i), key.inputs[0])
            current = over(current, convert(key.outputs[0], "Linear", "sRGB"), True)
        current = convert(current, "sRGB", "Linear")
    comp = place(nodes.new("CompositorNodeComposite"))
    comp.use_alpha = True
    links.new(current, comp.inputs[0])
    return layers


def load(folder, scene=None, samples=32, setup_render=True):
    """Imports the bundle in `folder` into `scene` (the current one by default). With
    `setup_render`, also sets the scene up to render as Fabrica draws (Cycles, size, colour
    management, view layers and the compositor's nodes); without, only adds the collections,
    objects, materials, camera and light. Returns a summary: {"objects": [...], "disks": n,
    "warnings": [...], "seconds": t}."""
    t0 = time.perf_counter()
    scene = scene or bpy.context.scene
    m = read_manifest(folder)
    # Everything is read and checked before the scene is touched.
    objects = []
    for o in m["objects"]:
        passes = []
        for p in o["passes"]:
            cols = {"centre": 3, "normal": 3, "radius": 1, "colour": 4, "pen": 1}
            names = ("centre", "normal", "radius", "colour") + (("pen",) if p["pass"] == "silhouette" else ())
            arrays = {k: _array(folder, p["arrays"][k], p["count"], cols[k]) for k in names}
            if p["pass"] == "silhouette":
                # The pen's thickness each side; a bundle without it (before 2026-12-16) has the
                # pen's width there.
                depth = p["arrays"].get("pen_depth")
                arrays["pen_depth"] = arrays["pen"] if depth is None else _array(folder, depth, p["count"], 1)
            passes.append((p["pass"], arrays))
        faces = edges = None
        if o.get("faces") is not None:
            f = o["faces"]
            v, t = f["vertices"], f["triangles"]
            faces = {"position": _array(folder, f["arrays"]["position"], v, 3),
                     "colour": _array(folder, f["arrays"]["colour"], v, 4),
                     "triangles": _array(folder, f["arrays"]["triangles"], t, 3, np.int32)}
            tri = faces["triangles"]
            if t and (tri.min() < 0 or tri.max() >= v):
                _fail(os.path.join(folder, f["arrays"]["triangles"]), "a vertex index outside 0 .. %d" % (v - 1))
        if o.get("edges") is not None and o["edges"]["count"] > 0:
            e = o["edges"]
            edges = {"a": _array(folder, e["arrays"]["a"], e["count"], 3),
                     "b": _array(folder, e["arrays"]["b"], e["count"], 3),
                     "pen": _array(folder, e["arrays"]["pen"], e["count"], 1)}
        objects.append((o, passes, faces, edges))

    bounds = None
    if isinstance(m.get("bounds"), dict):
        bounds = (_vector(folder, "bounds.min", m["bounds"].get("min")), _vector(folder, "bounds.max", m["bounds"].get("max")))

    if setup_render:
        _render_settings(scene, m, samples)
    title = m.get("title") if isinstance(m.get("title"), str) else ""
    top = bpy.data.collections.new("Fabrica " + title if title else "Fabrica")
    scene.collection.children.link(top)
    roles = {}
    material = flat_material()
    groups = {False: disk_group(material, False), True: disk_group(material, True)}
    summary = {"objects": [], "disks": 0, "warnings": []}
    opaque, translucent = [], []
    mesh_material = None
    for i, (o, passes, faces, edges) in enumerate(objects):
        role = ROLES[o.get("role", "")]
        if role not in roles:
            roles[role] = bpy.data.collections.new(role)
            top.children.link(roles[role])
        name = o["name"] or "object %d" % i
        coll = bpy.data.collections.new("%02d %s" % (i, name))
        roles[role].children.link(coll)
        coll["fabrica_object"] = int(o.get("object", i)) if isinstance(o.get("object", i), int) else i
        entry = {"name": o["name"], "role": o.get("role", ""), "collection": coll.name, "passes": {}}
        for pass_name, arrays in passes:
            obj = _point_object("%s / %s" % (name, pass_name), arrays, pass_name == "silhouette", coll, groups[pass_name == "silhouette"])
            obj["fabrica_pass"] = pass_name
            obj["fabrica_disks"] = len(arrays["radius"])
            entry["passes"][pass_name] = {"object": obj.name, "disks": len(arrays["radius"])}
            summary["disks"] += len(arrays["radius"])
        if faces is not None:
            if mesh_material is None:
                mesh_material = _attribute_material("Fabrica faces", "GEOMETRY", "fabrica_colour")
            obj = _faces_object("%s / faces" % name, faces, coll, mesh_material)
            obj["fabrica_pass"] = "faces"
            entry["faces"] = {"object": obj.name, "triangles": len(faces["triangles"])}
            summary["triangles"] = summary.get("triangles", 0) + len(faces["triangles"])
        if edges is not None:
            obj = _edges_object("%s / silhouette edges" % name, edges, o["edges"]["colour"], coll)
            obj["fabrica_pass"] = "silhouette"
            entry["edges"] = {"object": obj.name, "pieces": len(edges["pen"])}
        summary["objects"].append(entry)
        if o.get("translucent"):
            translucent.append((coll, name))
        else:
            opaque.append(coll)
    cam = _camera(m, bounds)
    top.objects.link(cam)
    top.objects.link(_sun(m))
    if setup_render:
        scene.camera = cam
        opaque_layer = scene.view_layers[0]
        opaque_layer.name = "Fabrica opaque"
        _compositor(scene, m, opaque_layer, opaque, translucent)
    elif translucent:
        summary["warnings"].append(
            "translucent objects blend in Fabrica's order only with 'Set up rendering'")
    summary["seconds"] = time.perf_counter() - t0
    return summary
