"""Headless OpenGL renderer of the simulated terrain: RGB + z-depth for any pinhole pose.

moderngl on an EGL standalone context (Mesa llvmpipe on CPU machines). One frame:
  1. shadow pass: an orthographic depth map of the rocks seen from the sun, covering
     the visible ground up to ``shadow_max_distance_m`` from the camera;
  2. colour pass: Lambertian shading (albedo x (ambient + sun * cos * shadow)), gamma
     2.2, black lunar sky; a second float attachment receives the z-depth.
Shadows cast by the relief come from static "horizon height" grids S(x, y) computed
once (``sun_horizon.sun_horizon_grid``, 0.5 m over the fine extent, coarse resolution
beyond): a surface point is lit iff z >= S(x, y). Shadow = min(rock map, relief).

Level of detail (geometry clipmap): ``levels`` nested square grids of (2n)^2 cells
around the camera, spacing doubling per level (level 0 = the fine height grid's
spacing). Each level is snapped to twice its spacing, leaves a hole for the
next finer level (one of 9 index buffers) and a skirt one cell wide, slightly below the
terrain, under the next level against cracks. Heights come from the two height
textures (fine where it exists, else coarse) with mip-mapping on coarse levels.
Rocks: instanced icospheres scaled to each rock's hemi-ellipsoid (3 mesh LODs by
distance), culled by distance, view cone and projected size (``min_rock_px``).

Conventions: camera poses are 4x4 camera-to-world matrices in map (x east, y north,
z up) with OpenCV optical axes (x right, y down, z forward). Images: row 0 = top.
Depth: float32 z along the optical axis [m]; sky (no surface) = +inf (REP-118
"too far"). RGB: uint8 (H, W, 3).
"""
from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from nerf_nav.config_utils import doc_field, require
from nerf_nav.errors import InputError, NerfNavError
from nerf_nav.sim.camera import PinholeCamera
from nerf_nav.sim.world import World

_LOG = logging.getLogger(__name__)


class RendererUnavailableError(NerfNavError):
    """No OpenGL context could be created (moderngl/EGL missing or broken)."""


@dataclasses.dataclass(frozen=True)
class RenderConfig:
    """Settings of a TerrainRenderer (level of detail, shadows, rocks, clip planes)."""

    levels: int = doc_field(8, "Clipmap levels [count].")
    grid_n: int = doc_field(32, "Half size of each clipmap level [cells].")
    shadow_map_size: int = doc_field(1024, "Sun depth-map side [texels].")
    shadow_max_distance_m: float = doc_field(40.0, "Default reach of the shadow map from the camera (per call in "
                                             "``render``); beyond it surfaces are lit unshadowed [m].")
    rock_max_distance_m: float | None = doc_field(120.0, "Rocks farther from the camera are not drawn (None: all) [m].")
    rock_lod_distance_m: float = doc_field(12.0, "Rocks nearer than this use the 80-face mesh, nearer than a third "
                                           "of it the 320-face one; farther ones 20 faces [m].")
    rock_shape_noise: float = doc_field(0.12, "Relative radial irregularity of rock meshes (0 = exact ellipsoid) [-].")
    texture_detail: float = doc_field(0.35, "Amplitude of the procedural regolith texture (0 = flat albedo) [-].")
    near_m: float = doc_field(0.2, "Near clip plane [m].")
    far_m: float = doc_field(6000.0, "Far clip plane [m].")
    shadows: bool = doc_field(True, "False disables the shadow pass.")
    shadow_occluder_reach_m: float = doc_field(150.0, "Relief farther than this towards the sun casts no shadow "
                                               "(4x this beyond the fine grid) [m].")
    min_rock_px: float = doc_field(0.75, "Rocks whose diameter would span fewer pixels are not drawn [px].")

    def __post_init__(self) -> None:
        n = type(self).__name__
        require(self.levels >= 1, n, "levels", self.levels, "must be >= 1")
        require(self.grid_n >= 1, n, "grid_n", self.grid_n, "must be >= 1")
        require(self.shadow_map_size >= 1, n, "shadow_map_size", self.shadow_map_size, "must be >= 1")
        require(0 < self.near_m < self.far_m, n, "near_m", self.near_m, "must be in (0, far_m)")


@dataclasses.dataclass(frozen=True)
class RenderResult:
    """One rendered view."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None  # (H, W) float32 z-depth [m], +inf for sky; None if not requested


@dataclasses.dataclass(frozen=True)
class StereoImages:
    """A rendered rectified stereo pair."""

    left_rgb: np.ndarray  # (H, W, 3) uint8
    right_rgb: np.ndarray  # (H, W, 3) uint8
    left_depth: np.ndarray | None  # (H, W) float32 z-depth of the left camera [m], +inf = sky
    left_c2w: np.ndarray  # (4, 4) left camera-to-map (OpenCV axes)
    right_c2w: np.ndarray  # (4, 4) right camera-to-map (OpenCV axes)


# --------------------------------------------------------------------------- GLSL
_TERRAIN_VS = """
#version 330
in vec3 in_pos;
in vec3 in_normal;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec3 v_world;
out vec3 v_normal;
out float v_depth;
void main() {
    v_world = in_pos;
    v_normal = in_normal;
    vec4 pc = u_view * vec4(in_pos, 1.0);
    v_depth = pc.z;
    gl_Position = u_proj * pc;
}
"""

_SHADE = """
uniform sampler2DShadow u_shadow;   // sun depth map of the rocks near the camera
uniform sampler2D u_sfine;          // terrain horizon height S(x, y), fine extent
uniform sampler2D u_scoarse;        // ... coarse extent
uniform vec4 u_sfine_ext;           // x0, y0, res, unused
uniform vec2 u_sfine_size;
uniform vec4 u_scoarse_ext;
uniform vec2 u_scoarse_size;
uniform mat4 u_light_vp;
uniform vec3 u_sun;
uniform float u_irradiance;
uniform float u_ambient;
uniform float u_shadow_bias;
uniform int u_use_shadow;
float rock_shadow_at(vec3 p, vec3 n) {
    vec4 lp = u_light_vp * vec4(p + n * u_shadow_bias, 1.0);
    vec3 q = lp.xyz * 0.5 + 0.5;
    if (any(lessThan(q, vec3(0.0))) || any(greaterThan(q, vec3(1.0)))) return 1.0;
    return texture(u_shadow, vec3(q.xy, q.z - 0.0005));
}
float terrain_shadow_at(vec3 p, float dist) {
    // lit iff z >= S(x, y); the tolerance grows with distance (coarser terrain levels)
    vec2 qf = (p.xy - u_sfine_ext.xy) / u_sfine_ext.z;
    float S;
    if (all(greaterThanEqual(qf, vec2(0.0))) && all(lessThanEqual(qf, u_sfine_size - 1.0))) {
        S = texture(u_sfine, (qf + 0.5) / u_sfine_size).r;
    } else {
        vec2 qc = (p.xy - u_scoarse_ext.xy) / u_scoarse_ext.z;
        S = texture(u_scoarse, (qc + 0.5) / u_scoarse_size).r;
    }
    float tol = 0.03 + 0.004 * dist;
    return smoothstep(-tol, tol, p.z - S);
}
vec3 shade(float albedo, vec3 p, vec3 n, float dist) {
    float lam = max(dot(n, u_sun), 0.0);
    float s = 0.0;
    if (lam > 0.0) {
        s = u_use_shadow == 1 ? min(rock_shadow_at(p, n), terrain_shadow_at(p, dist)) : 1.0;
    }
    float lin = albedo * u_irradiance * (u_ambient + lam * s);
    return vec3(pow(clamp(lin, 0.0, 1.0), 1.0 / 2.2));
}
"""

_TERRAIN_FS = """
#version 330
""" + _SHADE + """
in vec3 v_world;
in vec3 v_normal;
in float v_depth;
uniform sampler2D u_albedo;
uniform sampler2D u_noise;
uniform vec4 u_albedo_ext;
uniform vec2 u_albedo_size;
uniform float u_detail;   // amplitude of procedural albedo texture
uniform vec3 u_cam;
layout(location = 0) out vec4 f_color;
layout(location = 1) out float f_depth;
void main() {
    vec2 p = v_world.xy;
    vec3 n = normalize(v_normal);
    vec2 auv = ((p - u_albedo_ext.xy) / u_albedo_ext.z + 0.5) / u_albedo_size;
    float albedo = texture(u_albedo, auv).r;
    // regolith grain: a tiling noise texture at three scales (mip-mapping band-limits it)
    float t = (texture(u_noise, p * (1.0 / 10.24)).r - 0.5)
            + 0.8 * (texture(u_noise, mat2(0.8, 0.6, -0.6, 0.8) * p * (1.0 / 40.96)).r - 0.5)
            + 0.6 * (texture(u_noise, mat2(0.6, -0.8, 0.8, 0.6) * p * (1.0 / 163.84)).r - 0.5);
    albedo *= 1.0 + u_detail * 2.0 * t;
    f_color = vec4(shade(albedo, v_world, n, v_depth), 1.0);
    f_depth = v_depth;
}
"""

_ROCK_VS = """
#version 330
in vec3 in_pos;
in vec3 i_center;
in vec3 i_axes;
in float i_yaw;
in float i_albedo;
in float i_seed;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_shape_noise;
out vec3 v_world;
out float v_depth;
out float v_albedo;
float h3(vec3 p) { return fract(sin(dot(p, vec3(12.9898, 78.233, 37.719))) * 43758.5453); }
void main() {
    vec3 v = in_pos;
    float r = 1.0 + u_shape_noise * (2.0 * h3(floor(v * 2.5 + 0.5) + i_seed) - 1.0);
    if (v.z < 0.0) v.z *= 0.5;  // shallow buried part
    vec3 l = v * r * i_axes;
    float c = cos(i_yaw), s = sin(i_yaw);
    vec3 w = i_center + vec3(c * l.x - s * l.y, s * l.x + c * l.y, l.z);
    v_world = w;
    v_albedo = i_albedo;
    vec4 pc = u_view * vec4(w, 1.0);
    v_depth = pc.z;
    gl_Position = u_proj * pc;
}
"""

_ROCK_FS = """
#version 330
""" + _SHADE + """
in vec3 v_world;
in float v_depth;
in float v_albedo;
uniform vec3 u_cam;
layout(location = 0) out vec4 f_color;
layout(location = 1) out float f_depth;
void main() {
    vec3 n = normalize(cross(dFdx(v_world), dFdy(v_world)));
    if (dot(n, u_cam - v_world) < 0.0) n = -n;
    f_color = vec4(shade(v_albedo, v_world, n, v_depth), 1.0);
    f_depth = v_depth;
}
"""

_DEPTH_ONLY_FS = """
#version 330
void main() { }
"""


# --------------------------------------------------------------------------- meshes
def _icosphere(subdiv: int) -> np.ndarray:
    """Triangle soup (T*3, 3) float32 of a unit icosphere."""
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
             (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    tris = np.array([[verts[i] for i in f] for f in faces], dtype=np.float64)
    tris /= np.linalg.norm(tris, axis=-1, keepdims=True)
    for _ in range(subdiv):
        a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        tris = np.concatenate([np.stack(x, axis=1) for x in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
        tris /= np.linalg.norm(tris, axis=-1, keepdims=True)
    return tris.reshape(-1, 3).astype(np.float32)


def _grid_indices(n: int, hole: tuple[int, int] | None) -> np.ndarray:
    """Triangle indices of the grid, leaving out the cells of a (n x n)-cell hole centred at ``hole`` (grid units)."""
    m = 2 * n + 3
    i, j = np.meshgrid(np.arange(m - 1), np.arange(m - 1), indexing="ij")  # i: row (y), j: column (x)
    keep = np.ones(i.shape, dtype=bool)
    if hole is not None:
        cx, cy = j - n - 1, i - n - 1  # lower-left grid coordinate of each cell
        hx, hy = hole
        h = n // 2
        keep = ~((cx >= hx - h) & (cx + 1 <= hx + h) & (cy >= hy - h) & (cy + 1 <= hy + h))
    a = (i * m + j)[keep]
    b, c, d = a + 1, a + m, a + m + 1
    return np.column_stack([a, b, d, a, d, c]).ravel().astype(np.int32)


def projection_matrix(cam: PinholeCamera, near: float, far: float) -> np.ndarray:
    """OpenCV optical frame -> GL clip space; pixel centres match OpenCV (u, v) with row 0 on top."""
    w, h = cam.width, cam.height
    p = np.zeros((4, 4))
    p[0, 0] = 2 * cam.fx / w
    p[0, 2] = 2 * (cam.cx + 0.5) / w - 1
    p[1, 1] = -2 * cam.fy / h
    p[1, 2] = 1 - 2 * (cam.cy + 0.5) / h
    p[2, 2] = (far + near) / (far - near)
    p[2, 3] = -2 * far * near / (far - near)
    p[3, 2] = 1.0
    return p


def _gl(m: np.ndarray) -> bytes:
    """A 4x4 matrix as column-major float32 bytes for a GLSL mat4."""
    return np.asarray(m, dtype=np.float32).T.tobytes()


class TerrainRenderer:
    """Renders a ``World`` for arbitrary pinhole poses (see module docstring)."""

    def __init__(self, world: World, config: RenderConfig | None = None, **overrides) -> None:
        """Create the GL context and upload the world.

        Args:
            world: the terrain and rocks.
            config: the renderer's settings (RenderConfig(); see its fields).
            overrides: RenderConfig fields to replace, by name (e.g. ``shadows=False``).

        Raises:
            RendererUnavailableError: no EGL/OpenGL 3.3 context.
            TypeError: an override that is no RenderConfig field.
        """
        config = dataclasses.replace(config or RenderConfig(), **overrides)
        self.config = config
        try:
            import moderngl
        except ImportError as exc:  # pragma: no cover - moderngl is pinned in requirements.txt
            raise RendererUnavailableError(f"moderngl is not installed ({exc}); pip install moderngl") from exc
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        except Exception as exc:
            raise RendererUnavailableError(
                f"cannot create a headless OpenGL (EGL) context: {exc}. Needs Mesa's EGL (libEGL, llvmpipe) "
                "or a GPU driver; see docs/sim.md") from exc
        self._mgl = moderngl
        self.world = world
        self.levels = int(config.levels)
        self.grid_n = int(config.grid_n)
        self.shadow_map_size = int(config.shadow_map_size)
        self.shadow_max_distance_m = float(config.shadow_max_distance_m)
        self.rock_max_distance_m = config.rock_max_distance_m
        self.rock_lod_distance_m = float(config.rock_lod_distance_m)
        self.rock_shape_noise = float(config.rock_shape_noise)
        self.texture_detail = float(config.texture_detail)
        self.near_m, self.far_m = float(config.near_m), float(config.far_m)
        self.shadows = bool(config.shadows)
        self.shadow_occluder_reach_m = float(config.shadow_occluder_reach_m)
        self.min_rock_px = float(config.min_rock_px)
        self.gl_renderer = self.ctx.info.get("GL_RENDERER", "?")
        self._fbos: dict[tuple[int, int], tuple] = {}
        with self.ctx:
            self._setup_textures()
            self._setup_programs()
            self._setup_meshes()
        _LOG.info("renderer on %s: %d levels x %d^2 cells, shadow map %d, %d rocks", self.gl_renderer, self.levels,
                  2 * self.grid_n, self.shadow_map_size, len(world.rocks))

    # ------------------------------------------------------------ setup
    def _mip_texture(self, grid) -> object:
        z = np.ascontiguousarray(grid.z, dtype=np.float32)
        tex = self.ctx.texture((z.shape[1], z.shape[0]), 1, z.tobytes(), dtype="f4")
        tex.build_mipmaps()
        tex.filter = (self._mgl.LINEAR_MIPMAP_LINEAR, self._mgl.LINEAR)
        tex.repeat_x = tex.repeat_y = False
        return tex

    def _plain_texture(self, grid) -> object:
        z = np.ascontiguousarray(grid.z, dtype=np.float32)
        tex = self.ctx.texture((z.shape[1], z.shape[0]), 1, z.tobytes(), dtype="f4")
        tex.filter = (self._mgl.LINEAR, self._mgl.LINEAR)
        tex.repeat_x = tex.repeat_y = False
        return tex

    def _setup_textures(self) -> None:
        w = self.world
        self.tex_albedo = self._mip_texture(w.albedo)
        noise = np.random.default_rng(12345).integers(0, 256, (256, 256), dtype=np.uint8)
        self.tex_noise = self.ctx.texture((256, 256), 1, noise.tobytes())
        self.tex_noise.build_mipmaps()
        self.tex_noise.filter = (self._mgl.LINEAR_MIPMAP_LINEAR, self._mgl.LINEAR)
        self.tex_noise.repeat_x = self.tex_noise.repeat_y = True
        # terrain cast shadows: static horizon heights (the sun does not move)
        from nerf_nav.sim.sun_horizon import sun_horizon_grid

        f, c = w.fine, w.coarse
        self.sun_fine = sun_horizon_grid(w.ground_height_at, (f.x0, f.y0, f.x1, f.y1), max(0.5, f.res), w.sun_dir,
                                         self.shadow_occluder_reach_m)
        self.sun_coarse = sun_horizon_grid(w.ground_height_at, (c.x0, c.y0, c.x1, c.y1), c.res, w.sun_dir,
                                           4 * self.shadow_occluder_reach_m)
        self.tex_sfine = self._plain_texture(self.sun_fine)
        self.tex_scoarse = self._plain_texture(self.sun_coarse)
        self.shadow_tex = self.ctx.depth_texture((self.shadow_map_size, self.shadow_map_size))
        self.shadow_tex.compare_func = "<="
        self.shadow_tex.filter = (self._mgl.LINEAR, self._mgl.LINEAR)
        self.shadow_tex.repeat_x = self.shadow_tex.repeat_y = False
        self.shadow_fbo = self.ctx.framebuffer(depth_attachment=self.shadow_tex)

    def _setup_programs(self) -> None:
        ctx = self.ctx
        self.prog_terrain = ctx.program(vertex_shader=_TERRAIN_VS, fragment_shader=_TERRAIN_FS)
        self.prog_rock = ctx.program(vertex_shader=_ROCK_VS, fragment_shader=_ROCK_FS)
        self.prog_rock_depth = ctx.program(vertex_shader=_ROCK_VS, fragment_shader=_DEPTH_ONLY_FS)
        w = self.world
        self._set(self.prog_terrain, "u_albedo", 2)
        self._set(self.prog_terrain, "u_noise", 4)
        self._set(self.prog_terrain, "u_albedo_ext", (w.albedo.x0, w.albedo.y0, w.albedo.res, 0.0))
        self._set(self.prog_terrain, "u_albedo_size", (w.albedo.z.shape[1], w.albedo.z.shape[0]))
        self._set(self.prog_terrain, "u_detail", self.texture_detail)
        for prog in (self.prog_terrain, self.prog_rock):
            self._set(prog, "u_shadow", 3)
            self._set(prog, "u_sfine", 5)
            self._set(prog, "u_scoarse", 6)
            for name, g in (("u_sfine", self.sun_fine), ("u_scoarse", self.sun_coarse)):
                self._set(prog, name + "_ext", (g.x0, g.y0, g.res, 0.0))
                self._set(prog, name + "_size", (g.z.shape[1], g.z.shape[0]))
            self._set(prog, "u_sun", tuple(float(v) for v in w.sun_dir))
            self._set(prog, "u_irradiance", w.sun_irradiance)
            self._set(prog, "u_ambient", w.sun_ambient)
        for prog in (self.prog_rock, self.prog_rock_depth):
            self._set(prog, "u_shape_noise", self.rock_shape_noise)

    @staticmethod
    def _set(prog, name: str, value) -> None:
        if name in prog:
            prog[name].value = value

    def _setup_meshes(self) -> None:
        ctx = self.ctx
        if self.grid_n % 2:
            raise ValueError(f"grid_n={self.grid_n} must be even")
        n3 = 2 * self.grid_n + 3
        self._level_vbos = [ctx.buffer(reserve=n3 * n3 * 6 * 4, dynamic=True) for _ in range(self.levels)]
        self._level_keys: list[tuple | None] = [None] * self.levels
        # level 0: full grid; coarser levels: ring with the finer level's hole at offset (-1..1, -1..1) cells
        self._terrain_vaos: dict[tuple[int, object], object] = {}
        self._grid_ibos = {}
        holes = [None] + [(hx, hy) for hx in (-1, 0, 1) for hy in (-1, 0, 1)]
        for hole in holes:
            ibo = ctx.buffer(_grid_indices(self.grid_n, hole).tobytes())
            self._grid_ibos[hole] = ibo
            for k in range(self.levels):
                self._terrain_vaos[(k, hole)] = ctx.vertex_array(
                    self.prog_terrain, [(self._level_vbos[k], "3f 3f", "in_pos", "in_normal")], ibo)
        r = self.world.rocks
        n = len(r)
        # per-instance: centre(3) axes(3) yaw albedo seed
        inst = np.zeros((max(n, 1), 9), dtype=np.float32)
        if n:
            inst[:, 0], inst[:, 1], inst[:, 2] = r.x, r.y, r.z_base
            inst[:, 3], inst[:, 4], inst[:, 5] = r.r1, r.r2, r.height
            inst[:, 6], inst[:, 7] = r.yaw, r.albedo
            inst[:, 8] = np.arange(n) % 997
        self._rock_inst = inst
        self._rock_xy = np.column_stack([r.x, r.y]) if n else np.zeros((0, 2))
        self._rock_meshes = {}
        # the lower half of a rock is buried: drop triangles entirely below z = -0.35 (unit sphere);
        # the sun's depth map uses the coarse mesh ("shadow" = "far")
        for lod, sub in (("close", 2), ("near", 1), ("far", 0)):
            tri = _icosphere(sub).reshape(-1, 3, 3)
            mesh = tri[tri[:, :, 2].max(axis=1) > -0.35].reshape(-1, 3)
            vbo = ctx.buffer(mesh.tobytes())
            ibuf = ctx.buffer(reserve=max(n, 1) * 9 * 4, dynamic=True)
            vaos = {}
            for key, prog in (("color", self.prog_rock), ("depth", self.prog_rock_depth)):
                vaos[key] = ctx.vertex_array(prog, [(vbo, "3f", "in_pos"),
                                                    (ibuf, "3f 3f 1f 1f 1f /i", "i_center", "i_axes", "i_yaw",
                                                     "i_albedo", "i_seed")], skip_errors=True)
            self._rock_meshes[lod] = (vbo, ibuf, vaos, mesh.shape[0])
        self._rock_meshes["shadow"] = self._rock_meshes["far"]

    def _fbo(self, w: int, h: int):
        key = (w, h)
        if key not in self._fbos:
            color = self.ctx.renderbuffer((w, h), 4)
            depth_f = self.ctx.renderbuffer((w, h), 1, dtype="f4")
            zbuf = self.ctx.depth_renderbuffer((w, h))
            self._fbos[key] = (self.ctx.framebuffer(color_attachments=[color, depth_f], depth_attachment=zbuf),)
        return self._fbos[key][0]

    # ------------------------------------------------------------ drawing
    def _level_vertices(self, k: int, c: np.ndarray) -> None:
        """(Re)compute level k's vertex buffer (positions + normals) for snapped centre c, if it moved."""
        key = (float(c[0]), float(c[1]))
        if self._level_keys[k] == key:
            return
        n = self.grid_n
        s = self.world.fine.res * 2 ** k
        kk = np.arange(-n - 2, n + 3, dtype=np.float64)  # one extra ring for central differences
        xs = c[0] + kk * s
        ys = c[1] + kk * s
        z = self.world.ground_height_at(xs[None, :], ys[:, None])  # (2n+5, 2n+5), rows = y
        gx = (z[1:-1, 2:] - z[1:-1, :-2]) / (2 * s)
        gy = (z[2:, 1:-1] - z[:-2, 1:-1]) / (2 * s)
        zc = z[1:-1, 1:-1].copy()  # (2n+3)^2 nodes -n-1..n+1
        xx, yy = np.meshgrid(xs[1:-1], ys[1:-1])
        # skirt: the outermost ring reaches one cell into the next coarser level, slightly below the
        # terrain, so rays through T-junction cracks at the level border hit it (hidden elsewhere)
        ring = np.zeros(zc.shape, dtype=bool)
        ring[0, :] = ring[-1, :] = ring[:, 0] = ring[:, -1] = True
        zc[ring] -= 0.05 * s + 0.02
        nrm = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
        data = np.concatenate([np.stack([xx, yy, zc], axis=-1), nrm], axis=-1).astype(np.float32)
        self._level_vbos[k].write(data.tobytes())
        self._level_keys[k] = key

    def _draw_terrain(self, view: np.ndarray, proj: np.ndarray, center_xy: np.ndarray,
                      reach_m: float | None = None) -> None:
        """Draw the clipmap centred at ``center_xy``; levels beyond ``reach_m`` of it are skipped."""
        prog = self.prog_terrain
        self.tex_albedo.use(2)
        self.tex_noise.use(4)
        prog["u_view"].write(_gl(view))
        prog["u_proj"].write(_gl(proj))
        base = self.world.fine.res
        prev_c = None
        for k in range(self.levels):
            s = base * 2 ** k
            c = np.round(np.asarray(center_xy[:2], dtype=np.float64) / (2 * s)) * (2 * s)
            self._level_vertices(k, c)
            hole = None
            if prev_c is not None:
                off = np.round((prev_c - c) / s).astype(int)
                hole = (int(off[0]), int(off[1]))
            self._terrain_vaos[(k, hole)].render()
            prev_c = c
            if reach_m is not None and (self.grid_n - 1) * s > reach_m:
                break

    def _select_rocks(self, cam_pos: np.ndarray, fwd: np.ndarray, max_dist: float | None, cos_limit: float,
                      focal_px: float | None = None, slack_m: float = 1.0):
        """Rock ids to draw per mesh LOD (close, near, far): within ``max_dist``, inside a view cone
        (``slack_m`` beyond it), spanning >= min_rock_px."""
        empty = np.zeros(0, dtype=np.intp)
        if not len(self._rock_xy):
            return empty, empty, empty
        d = np.empty((len(self._rock_xy), 3))
        d[:, :2] = self._rock_xy - cam_pos[:2]
        d[:, 2] = self._rock_inst[:, 2] - cam_pos[2]
        dist = np.linalg.norm(d, axis=1)
        sel = np.ones(len(dist), dtype=bool)
        if max_dist is not None:
            sel &= dist < max_dist
        if cos_limit > -1.0:
            sel &= (d @ fwd) > cos_limit * dist - slack_m  # inside a cone around the axis
        if focal_px is not None and self.min_rock_px > 0:
            sel &= 2 * self._rock_inst[:, 3] * focal_px > self.min_rock_px * np.maximum(dist, 1e-3)
        close = sel & (dist < 0.33 * self.rock_lod_distance_m)
        near = sel & ~close & (dist < self.rock_lod_distance_m)
        return np.nonzero(close)[0], np.nonzero(near)[0], np.nonzero(sel & ~close & ~near)[0]

    def _draw_rocks(self, key: str, view: np.ndarray, proj: np.ndarray, groups,
                    lods=("close", "near", "far")) -> None:
        for lod, ids in zip(lods, groups):
            if ids.size == 0:
                continue
            vbo, ibuf, vaos, nverts = self._rock_meshes[lod]
            ibuf.write(self._rock_inst[ids].tobytes())
            vao = vaos[key]
            vao.program["u_view"].write(_gl(view))
            vao.program["u_proj"].write(_gl(proj))
            vao.render(vertices=nverts, instances=int(ids.size))

    def _shadow_pass(self, c2w: np.ndarray, cam: PinholeCamera, max_dist: float) -> np.ndarray:
        """Render the sun depth map of the rocks over the camera's visible ground (up to ``max_dist``).

        Returns the light view-projection matrix (world -> light clip space).
        """
        eye = c2w[:3, 3]
        ground_z = float(self.world.ground_height_at(eye[0], eye[1]))
        rays = np.array([[(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0]
                         for u in (0, cam.width - 1, cam.cx) for v in (0, cam.height - 1, cam.cy)])
        dirs = rays @ c2w[:3, :3].T
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        pts = []
        for dv in dirs:
            t = max_dist
            if dv[2] < -1e-6:
                t = min(t, (eye[2] - ground_z) / -dv[2])
            pts.append(eye + dv * t)
        pts.append(eye.copy())
        pts = np.array(pts)
        lo, hi = pts[:, :2].min(axis=0), pts[:, :2].max(axis=0)
        center = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, ground_z])
        half = max(0.5 * float(np.max(hi - lo)), 5.0) * 1.05
        sun = self.world.sun_dir
        light_dist = half * 1.5 + 20.0  # rocks only: occluders within metres of their shadows
        lz = -sun  # light looks along -sun
        up = np.array([0.0, 0.0, 1.0])
        lx = np.cross(lz, up)
        if np.linalg.norm(lx) < 1e-6:
            lx = np.array([1.0, 0.0, 0.0])
        lx /= np.linalg.norm(lx)
        ly = np.cross(lz, lx)
        # stabilise: snap the centre to whole texels in the light plane
        texel = 2 * half / self.shadow_map_size
        c_l = np.array([center @ lx, center @ ly, center @ lz])
        c_l[:2] = np.round(c_l[:2] / texel) * texel
        center = c_l[0] * lx + c_l[1] * ly + c_l[2] * lz
        eye_l = center - lz * light_dist
        view = np.eye(4)
        view[0, :3], view[1, :3], view[2, :3] = lx, ly, lz
        view[:3, 3] = -view[:3, :3] @ eye_l
        near, far = 1.0, light_dist + half * 1.5 + 20.0
        proj = np.zeros((4, 4))
        proj[0, 0] = 1 / half
        proj[1, 1] = 1 / half
        proj[2, 2] = 2 / (far - near)
        proj[2, 3] = -(far + near) / (far - near)
        proj[3, 3] = 1.0
        self.shadow_fbo.use()
        self.shadow_fbo.clear(depth=1.0)
        self.ctx.enable(self._mgl.DEPTH_TEST)
        self.ctx.disable(self._mgl.CULL_FACE)
        # terrain shadows come from the static horizon grids; the depth map holds rocks only. Casters: rocks in the view cone (+ a shadow length of slack) and inside the shadow box's
        # half diagonal; coarse mesh only
        half_diag = math.atan(math.hypot(cam.width / 2, cam.height / 2) / cam.fx)
        groups = self._select_rocks(eye, c2w[:3, 2], max_dist + 5.0, math.cos(min(half_diag + 0.1, math.pi)),
                                    slack_m=3.0)
        in_box = np.linalg.norm(self._rock_xy - center[:2], axis=1) < half * 1.45 + 1.0 if len(self._rock_xy) else None
        groups = tuple(g[in_box[g]] for g in groups) if in_box is not None else groups
        self._draw_rocks("depth", view, proj, (np.concatenate(groups),), lods=("shadow",))
        self._shadow_texel_m = texel
        return proj @ view

    def render(self, c2w: np.ndarray, camera: PinholeCamera, with_depth: bool = True,
               shadow_max_distance_m: float | None = None, light_vp: np.ndarray | None = None,
               lod_center_xy: np.ndarray | None = None) -> RenderResult:
        """Render one view.

        Args:
            c2w: (4, 4) camera-to-world, OpenCV optical axes, map frame [m].
            camera: intrinsics and image size.
            with_depth: also read back the z-depth image.
            shadow_max_distance_m: reach of the shadow map (None: the constructor's).
            light_vp: reuse the shadow map of a previous call (from ``last_light_vp``)
                instead of rendering a new one (stereo pairs share it).
            lod_center_xy: centre of the terrain level of detail (default: the camera's xy).

        Returns:
            RenderResult(rgb (H, W, 3) uint8, depth (H, W) float32 [m], +inf = sky).
        """
        with self.ctx:  # make this renderer's context current (several may coexist)
            return self._render(c2w, camera, with_depth, shadow_max_distance_m, light_vp, lod_center_xy)

    def _render(self, c2w: np.ndarray, camera: PinholeCamera, with_depth: bool,
                shadow_max_distance_m: float | None, light_vp: np.ndarray | None,
                lod_center_xy: np.ndarray | None) -> RenderResult:
        c2w = np.asarray(c2w, dtype=np.float64)
        if c2w.shape != (4, 4) or not np.all(np.isfinite(c2w)):
            raise InputError(f"c2w must be a finite 4x4 matrix, got shape {c2w.shape}")
        ctx = self.ctx
        use_shadow = self.shadows
        if use_shadow and light_vp is None:
            light_vp = self._shadow_pass(c2w, camera, shadow_max_distance_m or self.shadow_max_distance_m)
        self.last_light_vp = light_vp
        view = np.linalg.inv(c2w)
        proj = projection_matrix(camera, self.near_m, self.far_m)
        fbo = self._fbo(camera.width, camera.height)
        fbo.use()
        ctx.viewport = (0, 0, camera.width, camera.height)
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        ctx.enable(self._mgl.DEPTH_TEST)
        ctx.disable(self._mgl.CULL_FACE)
        eye = c2w[:3, 3]
        for prog in (self.prog_terrain, self.prog_rock):
            self._set(prog, "u_cam", tuple(float(v) for v in eye))
            self._set(prog, "u_use_shadow", 1 if use_shadow else 0)
            if use_shadow:
                prog["u_light_vp"].write(_gl(light_vp))
                self._set(prog, "u_shadow_bias", float(1.5 * getattr(self, "_shadow_texel_m", 0.05)))
        if use_shadow:
            self.shadow_tex.use(3)
            self.tex_sfine.use(5)
            self.tex_scoarse.use(6)
        self._draw_terrain(view, proj, eye[:2] if lod_center_xy is None else lod_center_xy)
        half_diag = math.atan(math.hypot(camera.width / 2, camera.height / 2) / camera.fx)
        groups = self._select_rocks(eye, c2w[:3, 2], self.rock_max_distance_m, math.cos(min(half_diag + 0.1, math.pi)),
                                    focal_px=camera.fx)
        self._draw_rocks("color", view, proj, groups)
        raw = fbo.read(components=3, attachment=0)
        rgb = np.frombuffer(raw, dtype=np.uint8).reshape(camera.height, camera.width, 3)[::-1].copy()
        depth = None
        if with_depth:
            rawd = fbo.read(components=1, attachment=1, dtype="f4")
            depth = np.frombuffer(rawd, dtype=np.float32).reshape(camera.height, camera.width)[::-1].copy()
            depth[depth <= 0] = np.inf
        return RenderResult(rgb=rgb, depth=depth)

    def render_stereo(self, rover_pose, rig=None, with_depth: bool = True) -> "StereoImages":
        """Render the rover's rectified stereo pair (one shared shadow map) and the left z-depth.

        Args:
            rover_pose: base_link-to-map as a 4x4 matrix or a ``RoverPose``.
            rig: the ``StereoRig`` (default ``StereoRig()``).
            with_depth: read back the left depth image.

        Returns:
            StereoImages(left_rgb, right_rgb (H, W, 3) uint8, left_depth (H, W) float32 [m] or None,
            left_c2w, right_c2w (4, 4) camera-to-map, OpenCV axes).
        """
        from nerf_nav.sim.camera import StereoRig

        rig = rig or StereoRig()
        t_map_base = rover_pose.matrix() if hasattr(rover_pose, "matrix") else np.asarray(rover_pose, dtype=np.float64)
        left = t_map_base @ rig.base_to_camera("left")
        right = t_map_base @ rig.base_to_camera("right")
        cam = rig.camera
        centre = t_map_base[:2, 3]
        res_l = self.render(left, cam, with_depth=with_depth, lod_center_xy=centre)
        res_r = self.render(right, cam, with_depth=False, light_vp=self.last_light_vp, lod_center_xy=centre)
        return StereoImages(left_rgb=res_l.rgb, right_rgb=res_r.rgb, left_depth=res_l.depth, left_c2w=left,
                            right_c2w=right)

    def release(self) -> None:
        """Free the GL context."""
        try:
            with self.ctx:
                self.ctx.release()
        except Exception:  # pragma: no cover - releasing twice or at interpreter exit
            pass
