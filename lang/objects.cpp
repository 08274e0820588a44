// Scene statements and objects: camera, light_source, global_settings, background, the primitives,
// CSG, object { IDENT } and the object modifiers.
#include "lang/expressions.h"
#include "lang/media_parser.h"
#include "lang/patterns.h"
#include "lang/compiled_object.h"
#include "lang/photons.h"
#include "lang/solids.h"

#include <algorithm>
#include <cmath>

namespace solidray {

namespace {

constexpr std::string_view kStatements[] = {"camera", "light_source", "global_settings", "background",
                                            "sky_sphere", "fog", "rainbow", "media", "atmosphere", "sphere",
                                            "box", "plane", "union", "merge", "intersection", "difference",
                                            "object"};

template <size_t N>
bool in(const std::string_view (&list)[N], std::string_view w) {
  return std::find(std::begin(list), std::end(list), w) != std::end(list);
}

std::string at_text(const SourceLoc& l) { return std::to_string(l.line) + ":" + std::to_string(l.col); }

// The keywords that start an object besides the solids.
constexpr std::string_view kCompoundObjects[] = {"union", "merge", "intersection", "difference", "object",
                                                 "light_source", "light_group"};

}  // namespace

bool Parser::is_object_keyword(std::string_view w) const {
  return find_solid_syntax(w) != nullptr || in(kCompoundObjects, w);
}

// transform_item = "translate" vector | "rotate" vector | "scale" vector | "matrix" vector12
//                | "transform" ( IDENT | "{" ... "}" ) ;
bool Parser::parse_transform_item(Transform* t) {
  PToken k = peek();
  if (k.tok.kind != TokenKind::keyword) return false;
  std::string_view w = k.tok.text;
  if (w == "translate") {
    next();
    *t = then(*t, translation(parse_vector()));
  } else if (w == "rotate") {
    next();
    *t = then(*t, rotation(parse_vector()));
  } else if (w == "scale") {
    next();
    PToken at = peek();
    Vec3 s = parse_vector();
    for (int i = 0; i < 3; i++) {
      if (s[i] == 0.0) {
        warn(at.tok, "scale by 0 is ignored on that axis (POV-Ray uses 1)");
        s[i] = 1.0;
      }
    }
    *t = then(*t, scaling(s));
  } else if (w == "matrix") {
    next();
    PToken open = next();
    if (!is_text(open, "<")) fail(open.tok, "expected '<' and 12 values after 'matrix', found " + describe(open.tok));
    double m[12];
    AngleContext angle(*this, true);
    for (int i = 0; i < 12; i++) {
      m[i] = parse_float();
      if (i < 11) expect_symbol(",", "between the 12 values of 'matrix'");
    }
    expect_symbol(">", "after the 12 values of 'matrix'");
    *t = then(*t, pov_matrix(m));
  } else if (w == "transform") {
    next();
    PToken n = peek();
    if (n.sym) {
      next();
      auto* tr = std::get_if<std::shared_ptr<const Transform>>(&n.sym->data);
      if (!tr) fail(n.tok, "'" + std::string(n.tok.text) + "' is a " + type_name(*n.sym) + ", not a transform");
      *t = then(*t, **tr);
    } else {
      *t = then(*t, parse_transform_block(k));
    }
  } else {
    return false;
  }
  return true;
}

// transform_block = "{" [ IDENT ] { transform_item | "inverse" } "}" ;
Transform Parser::parse_transform_block(const PToken& keyword) {
  expect_open(keyword);
  Transform t;
  for (;;) {
    // next() first: it runs any directive before the item (#if ... #end inside the block).
    PToken n = next();
    if (is_text(n, "}")) return t;
    if (n.sym && std::holds_alternative<std::shared_ptr<const Transform>>(n.sym->data)) {
      t = then(t, *std::get<std::shared_ptr<const Transform>>(n.sym->data));
      continue;
    }
    if (is_text(n, "inverse")) {
      t = Transform{t.inv, t.m};
      continue;
    }
    unget(n);
    if (parse_transform_item(&t)) continue;
    fail_unclosed(keyword, next());
  }
}

namespace {

// POV-Ray's Mesh::Degenerate: the corners' cross product is exactly zero.
bool pov_degenerate(const Mesh& m, const MeshFace& f) {
  const Vec3 a = m.vertices[f.v[0]] - m.vertices[f.v[1]], b = m.vertices[f.v[2]] - m.vertices[f.v[1]];
  return glm::length(glm::cross(a, b)) == 0.0;
}

// camera_mesh = ( "mesh" | "mesh2" ) "{" ( IDENT | mesh items ) { transform_item } "}" ;  a declared
// mesh is shared, not copied (a mesh_camera may name one mesh a hundred times, as POV-Ray shares it).
MeshCameraMesh parse_camera_mesh(Parser& p, const PToken& k) {
  MeshCameraMesh m;
  ObjectPtr obj;
  const PToken open = p.next();
  const PToken id = p.peek();
  if (is_text(open, "{") && id.sym && std::holds_alternative<ObjectPtr>(id.sym->data)) {
    obj = std::get<ObjectPtr>(id.sym->data);
    p.next();
    m.transform = obj->transform;
    for (;;) {
      const PToken n = p.next();  // next() first: it expands macros and runs directives
      if (is_text(n, "}")) break;
      p.unget(n);
      Transform t;
      if (!p.parse_transform_item(&t))
        p.fail(n.tok, "expected a transform or '}' to close '" + std::string(k.tok.text) + "', found " + p.describe(n.tok));
      m.transform = then(m.transform, t);
    }
  } else {
    p.unget(open);
    obj = p.parse_object(k);
    m.transform = obj->transform;
  }
  const Mesh* mesh = obj->geom ? std::get_if<Mesh>(&*obj->geom) : nullptr;
  if (!mesh) p.fail(k.tok, "expected a mesh in 'mesh_camera'");
  m.mesh = std::shared_ptr<const Mesh>(obj, mesh);
  bool dropped = false;
  for (const MeshFace& f : mesh->faces) dropped = dropped || (is_text(k, "mesh") && pov_degenerate(*mesh, f));
  for (int i = 0; i < int(mesh->faces.size()) && dropped; i++)
    if (!pov_degenerate(*mesh, mesh->faces[size_t(i)])) m.faces.push_back(i);
  return m;
}

// mesh_camera = "mesh_camera" "{" float float [ float ] { mesh | mesh2 } [ "smooth" ] "}" ;  (no commas)
// with POV-Ray 3.7's checks (Parse_Mesh_Camera) and messages.
std::shared_ptr<const MeshCameraDesc> parse_mesh_camera(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  auto cam = std::make_shared<MeshCameraDesc>();
  const PToken rays_at = p.peek();
  cam->rays_per_pixel = int(p.parse_float());
  if (cam->rays_per_pixel <= 0) p.fail(rays_at.tok, "rays per pixel may not be 0");
  const PToken type_at = p.peek();
  cam->distribution = int(p.parse_float());
  if (cam->distribution < 0 || cam->distribution > 3) p.fail(type_at.tok, "unrecognized mesh_camera distribution method");
  if (cam->distribution >= 2 && cam->rays_per_pixel != 1)
    p.fail(rays_at.tok, "rays per pixel must be 1 for distribution method #2 or #3");
  const PToken next = p.peek();
  if (next.tok.kind == TokenKind::number || (next.sym && std::holds_alternative<double>(next.sym->data)) ||
      is_text(next, "-") || is_text(next, "(")) {
    const double max_distance = p.parse_float();
    if (max_distance != 0.0)
      p.unsupported(next.tok, Unsupported{"mesh_camera", next.tok.loc, "the maximum ray distance of"});
  }
  for (;;) {
    const PToken k = p.next();
    if (is_text(k, "mesh") || is_text(k, "mesh2")) {
      cam->meshes.push_back(parse_camera_mesh(p, k));
      continue;
    }
    if (is_text(k, "smooth")) {
      if (cam->distribution != 3) p.fail(k.tok, "smooth can only be used with distribution method #3");
      cam->smooth = true;
      p.expect_symbol("}", "to close 'mesh_camera'");
      break;
    }
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    p.fail(k.tok, "expected mesh or mesh2 in 'mesh_camera', found " + p.describe(k.tok));
  }
  if (cam->meshes.empty()) p.fail(keyword.tok, "'mesh_camera' needs a mesh or mesh2");
  if (cam->distribution == 0 && cam->rays_per_pixel > int(cam->meshes.size()))
    p.fail(rays_at.tok, "rays per pixel must be <= number of meshes for distribution method #0");
  if (cam->distribution == 3 && cam->meshes.size() > 1)
    p.warn(keyword.tok, "additional meshes after the first are ignored for distribution method #3");
  return cam;
}

}  // namespace

// camera = "camera" "{" [ IDENT ] { camera_item } "}" ;
CameraDesc Parser::parse_camera(const PToken& keyword) {
  expect_open(keyword);
  CameraDesc c;
  PToken first = peek();
  if (first.sym && std::holds_alternative<std::shared_ptr<const CameraDesc>>(first.sym->data)) {
    next();
    c = *std::get<std::shared_ptr<const CameraDesc>>(first.sym->data);
  }
  for (;;) {
    PToken k = next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) {
      // POV-Ray 3.7 checks this at the end of the block (its message, an error there too).
      if (c.has_look_at && c.location == c.look_at) fail(k.tok, "camera location and look_at point must be different");
      return c;
    }
    if (k.tok.kind == TokenKind::keyword) {
      if (w == "perspective") { c.kind = CameraKind::perspective; continue; }
      if (w == "orthographic") { c.kind = CameraKind::orthographic; continue; }
      if (w == "fisheye") { c.kind = CameraKind::fisheye; continue; }
      if (w == "ultra_wide_angle") { c.kind = CameraKind::ultra_wide_angle; continue; }
      if (w == "omnimax") { c.kind = CameraKind::omnimax; continue; }
      if (w == "panoramic") { c.kind = CameraKind::panoramic; continue; }
      if (w == "spherical") { c.kind = CameraKind::spherical; continue; }
      if (w == "cylinder") {
        // cylinder N: POV-Ray's four cylindrical projections.
        PToken at = peek();
        const int type = int(parse_float());
        if (type < 1 || type > 4) fail(at.tok, "cylinder camera type must be 1 to 4, found " + std::to_string(type));
        const CameraKind kinds[] = {CameraKind::cylinder1, CameraKind::cylinder2, CameraKind::cylinder3,
                                    CameraKind::cylinder4};
        c.kind = kinds[type - 1];
        continue;
      }
      if (w == "mesh_camera") { c.mesh_camera = parse_mesh_camera(*this, k); continue; }
      if (w == "location") { c.location = parse_vector(); continue; }
      if (w == "look_at") { c.look_at = parse_vector(); c.has_look_at = true; continue; }
      if (w == "right") { c.right = parse_vector(); c.has_right = true; continue; }
      if (w == "up") { c.up = parse_vector(); c.has_up = true; continue; }
      if (w == "direction") { c.direction = parse_vector(); continue; }
      if (w == "sky") { c.sky = parse_vector(); continue; }
      if (w == "angle") {
        PToken at = peek();
        c.angle = parse_float();
        c.has_angle = true;
        if (c.kind == CameraKind::spherical) {
          // angle H [, V]: V defaults to half of H.
          c.h_angle = c.angle;
          c.v_angle = accept_symbol(",") ? parse_float() : c.angle / 2.0;
          continue;
        }
        const bool planar = c.kind == CameraKind::perspective || c.kind == CameraKind::orthographic;
        if (c.angle < 0.0) fail(at.tok, "negative camera angle");
        if (planar && c.angle >= 180.0) fail(at.tok, "camera angle must be less than 180 degrees");
        continue;
      }
      if (parse_focal_blur_item(k, c)) continue;
      if (w == "normal") {
        NormalValue n = parse_normal(k, c.normal ? &*c.normal : nullptr);
        if (n.unsupported) continue;  // reported where it was read
        if (n.has_normal) c.normal = n.normal;
        continue;
      }
      unget(k);
      if (parse_transform_item(&c.transform)) continue;
      next();
    }
    if (k.tok.kind == TokenKind::end_of_file || is_text(k, "camera") || is_text(k, "light_source") || is_object_keyword(w))
      fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {
        "perspective", "orthographic", "location", "look_at", "right", "up", "direction", "sky", "angle",
        "translate", "rotate", "scale", "matrix", "transform", "aperture", "blur_samples", "focal_point",
        "confidence", "variance", "normal"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'camera'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

// focal_blur_item = "aperture" FLOAT | "blur_samples" [FLOAT ","] FLOAT | "focal_point" VECTOR
//                 | "confidence" FLOAT | "variance" FLOAT ;
bool Parser::parse_focal_blur_item(const PToken& k, CameraDesc& c) {
  const std::string_view w = k.tok.text;
  if (w == "aperture") { c.aperture = parse_float(); return true; }
  if (w == "focal_point") { c.focal_point = parse_vector(); return true; }
  if (w == "blur_samples") {
    // blur_samples MAX, or blur_samples MIN, MAX (POV-Ray's messages).
    PToken at = peek();
    const double first = parse_float();
    if (first <= 0.0) fail(at.tok, "illegal number of focal blur samples");
    accept_symbol(",");
    PToken second_at = peek();
    // POV-Ray's Allow_Float: a second number is read when one follows.
    const bool has_second = second_at.tok.kind == TokenKind::number || is_text(second_at, "-") ||
                            is_text(second_at, "+") || is_text(second_at, "(") ||
                            (second_at.sym && std::holds_alternative<double>(second_at.sym->data));
    if (!has_second) {
      c.blur_samples = int(first), c.blur_samples_min = 0;
      return true;
    }
    const int second = int(parse_float());
    if (second == 0) {
      c.blur_samples = int(first), c.blur_samples_min = 0;
    } else {
      if (first > second) fail(second_at.tok, "focal blur samples minimum must not be larger than maximum");
      c.blur_samples_min = int(first), c.blur_samples = second;
    }
    return true;
  }
  if (w == "confidence") {
    const double v = parse_float();
    if (v > 0.0 && v < 1.0) c.confidence = v;
    else warn(k.tok, "illegal confidence value; the default is used");
    return true;
  }
  if (w == "variance") {
    const double v = parse_float();
    if (v >= 0.0 && v <= 1.0) c.variance = v;
    else warn(k.tok, "illegal variance value; the default is used");
    return true;
  }
  return false;
}

namespace {

// Moves a light by a transform (lights have no object space of their own).
void transform_light(LightDesc& l, const Transform& t) {
  l.position = apply_point(t.m, l.position);
  l.point_at = apply_point(t.m, l.point_at);
  l.area_axis1 = apply_vector(t.m, l.area_axis1);
  l.area_axis2 = apply_vector(t.m, l.area_axis2);
  l.projected_transform = then(l.projected_transform, t);
}

// Moves a light's looks_like object with the light (copies: the nodes may be shared).
void transform_light_children(std::vector<ObjectPtr>& children, const Transform& t) {
  for (auto& child : children) {
    auto moved = std::make_shared<ObjectNode>(*child);
    moved->transform = then(moved->transform, t);
    child = moved;
  }
}

}  // namespace

// rainbow = "rainbow" "{" { "angle" float | "width" float | "direction" vector | "up" vector
//           | "distance" float | "jitter" float | "arc_angle" float | "falloff_angle" float
//           | colour_map } "}" ;  with POV-Ray's checks and its derived vectors and angles
static Rainbow parse_rainbow(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  Rainbow r;
  r.antisolar = Vec3(0.0);
  bool falloff_given = false, arc_given = false;
  // A half-angle in radians from degrees in 0..360 (POV-Ray's M_PI_360).
  auto half_angle = [&p](const char* what) {
    const PToken at = p.peek();
    const double degrees = p.parse_float();
    if (degrees < 0.0 || degrees > 360.0)
      p.fail(at.tok, std::string("illegal ") + what + " in 'rainbow': use a value from 0 to 360 degrees");
    return degrees * kPi / 360.0;
  };
  for (;;) {
    const PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (w == "angle") r.angle = p.parse_float();
    else if (w == "width") r.width = p.parse_float();
    else if (w == "direction") r.antisolar = p.parse_vector();
    else if (w == "up") r.up = p.parse_vector();
    else if (w == "distance") r.distance = p.parse_float();
    else if (w == "jitter") r.jitter = p.parse_float();
    else if (w == "arc_angle") r.arc_angle = half_angle("arc angle"), arc_given = true;
    else if (w == "falloff_angle") r.falloff_angle = half_angle("falloff angle"), falloff_given = true;
    else if (w == "color_map" || w == "colour_map") r.color_map = parse_color_map(p, k);
    else p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'rainbow'");
  }
  if (arc_given && !falloff_given) r.falloff_angle = r.arc_angle;
  if (r.arc_angle < r.falloff_angle) p.fail(keyword.tok, "the arc angle is smaller than the falloff angle in 'rainbow'");
  r.falloff_width = r.arc_angle - r.falloff_angle;
  if (std::abs(glm::dot(r.antisolar, r.antisolar)) < 1e-10) p.fail(keyword.tok, "the direction of 'rainbow' is the zero vector");
  if (std::abs(glm::dot(r.up, r.up)) < 1e-10) p.fail(keyword.tok, "the up vector of 'rainbow' is the zero vector");
  r.antisolar = glm::normalize(r.antisolar);
  r.up = glm::normalize(r.up);
  if (std::abs(1.0 - std::abs(glm::dot(r.up, r.antisolar))) < 1e-10)
    p.fail(keyword.tok, "the up and direction vectors of 'rainbow' are co-linear");
  // up made perpendicular to the direction: right = up × direction, then up = direction × right.
  r.right = glm::normalize(glm::cross(r.up, r.antisolar));
  r.up = glm::normalize(glm::cross(r.antisolar, r.right));
  r.angle = glm::radians(r.angle - 0.5 * r.width);
  r.width = glm::radians(r.width);
  return r;
}

// light_source = "light_source" "{" vector "," colour { light_item } "}" ;
static ObjectPtr parse_light(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  auto node = std::make_shared<ObjectNode>();
  node->loc = keyword.tok.loc;
  node->keyword = "light_source";
  LightDesc l;
  PToken first = p.peek();
  if (first.sym && std::holds_alternative<ObjectPtr>(first.sym->data) && std::get<ObjectPtr>(first.sym->data)->light) {
    p.next();
    l = *std::get<ObjectPtr>(first.sym->data)->light;
  } else {
    l.position = p.parse_vector();
    p.accept_symbol(",");
    VecValue c = p.parse_color();
    l.color = {c.c[0], c.c[1], c.c[2]};
  }
  std::vector<ObjectPtr> looks_like;  // the object shown at the light (POV-Ray's only child)
  for (;;) {
    PToken k = p.next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::keyword) {
      if (w == "color" || w == "colour" || w == "rgb") {
        p.unget(k);
        VecValue c = p.parse_color();
        l.color = {c.c[0], c.c[1], c.c[2]};
        continue;
      }
      if (w == "looks_like") {
        // looks_like { object object_mods }: read as 'object { ... }', moved to where the light is
        // now; the light's later transforms move both. It casts no shadows (POV-Ray).
        if (!looks_like.empty()) p.fail(k.tok, "only one 'looks_like' is allowed per light_source");
        PToken as_object = k;
        as_object.tok.text = "object";
        auto object = std::make_shared<ObjectNode>(*p.parse_object(as_object));
        object->flags |= kNoShadow;
        looks_like.push_back(object);
        transform_light_children(looks_like, translation(l.position));
        continue;
      }
      // POV-Ray keeps one light type, the last of spotlight, cylinder and shadowless written: a
      // shadowless light (a fill light) has no cone, and a spotlight after shadowless casts
      // shadows again.
      if (w == "spotlight") {
        l.kind = LightKind::spotlight;
        l.shadowless = false;
        l.radius = 30.0, l.falloff = 45.0, l.tightness = 0.0;
        continue;
      }
      if (w == "cylinder") {
        l.kind = LightKind::cylinder;
        l.shadowless = false;
        l.radius = 0.75, l.falloff = 1.0, l.tightness = 0.0, l.parallel = true;
        continue;
      }
      if (w == "area_light") {
        // area_light <axis1>, <axis2>, size1, size2
        l.area_light = true;
        l.area_axis1 = p.parse_vector();
        p.accept_symbol(",");
        l.area_axis2 = p.parse_vector();
        p.accept_symbol(",");
        l.area_size1 = std::max(1, int(p.parse_float()));
        p.accept_symbol(",");
        l.area_size2 = std::max(1, int(p.parse_float()));
        continue;
      }
      if (w == "adaptive") { l.adaptive = std::max(0, int(p.parse_float())); continue; }
      if (w == "jitter") { l.jitter = true; continue; }
      if (w == "circular") { l.circular = true; continue; }
      if (w == "orient") { l.orient = true; continue; }
      if (w == "area_illumination") {
        l.area_illumination = p.parse_bool_optional();
        if (l.area_illumination) p.skip_unsupported(k, Skip::nothing);
        continue;
      }
      if (w == "parallel") { l.parallel = true; continue; }
      if (w == "shadowless") {
        l.shadowless = true;
        l.kind = LightKind::point;
        continue;
      }
      // The cone's keywords belong to spotlights and cylinders (point_at to parallel lights too).
      const bool beam = l.kind != LightKind::point;
      if (w == "point_at" || w == "radius" || w == "falloff" || w == "tightness") {
        if (!beam && !(w == "point_at" && l.parallel))
          p.fail(k.tok, "'" + std::string(w) + "' cannot be used with a standard light source" +
                            (l.shadowless ? " (shadowless makes the light a fill light, without a cone)" : ""));
      }
      if (w == "point_at") { l.point_at = p.parse_vector(); continue; }
      if (w == "radius") { l.radius = p.parse_float(); continue; }
      if (w == "falloff") { l.falloff = p.parse_float(); continue; }
      if (w == "tightness") { l.tightness = p.parse_float(); continue; }
      if (w == "fade_distance") { l.fade_distance = p.parse_float(); continue; }
      if (w == "fade_power") { l.fade_power = p.parse_float(); continue; }
      if (w == "media_interaction") { l.media_interaction = p.parse_bool_optional(); continue; }
      if (w == "media_attenuation") { l.media_attenuation = p.parse_bool_optional(); continue; }
      if (w == "photons") { parse_light_photons(p, k, l.photon_flags); continue; }
      if (w == "projected_through") {
        // projected_through { object object_mods }: read as 'object { ... }'; the light's later
        // transforms move it (not the light's position, unlike looks_like).
        PToken as_object = k;
        as_object.tok.text = "object";
        const ObjectPtr object = p.parse_object(as_object);
        for (const auto* list : {&object->children, &object->clipped_by})
          for (const ObjectPtr& c : *list)
            if (c->unsupported) p.fail_unsupported(k.tok, *c->unsupported);
        if (object->unsupported) p.fail_unsupported(k.tok, *object->unsupported);
        l.projected_through = compile_object(*object);
        l.projected_transform = Transform{};
        continue;
      }
      p.unget(k);
      Transform t;
      if (p.parse_transform_item(&t)) {
        transform_light(l, t);
        transform_light_children(looks_like, t);
        continue;
      }
      p.next();
    }
    if (k.tok.kind == TokenKind::end_of_file || p.is_object_keyword(w) || is_text(k, "camera")) p.fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {
        "color", "spotlight", "cylinder", "parallel", "area_light", "adaptive", "circular", "orient", "shadowless", "point_at", "radius", "falloff", "tightness",
        "fade_distance", "fade_power", "looks_like", "translate", "rotate", "scale", "matrix", "transform"};
    std::string guess = closest_match(w, kItems);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'light_source'" +
                      (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
  node->light = std::make_shared<const LightDesc>(l);
  node->children = std::move(looks_like);
  return node;
}

std::shared_ptr<TextureValue> Parser::texture_copy(const ObjectNode& node) const {
  return std::make_shared<TextureValue>(node.texture ? *node.texture : *default_texture_);
}

namespace {

// What the modifiers of one object share while they are read.
struct ModsState {
  Parser& p;
  ObjectNode& node;
  const PToken& keyword;  // the object's keyword, for messages
  bool csg;               // child objects may follow
  // The texture this object owns alone (made by an earlier item here): later pigment and finish
  // items change it in place instead of copying it again.
  std::shared_ptr<TextureValue> own;

  std::shared_ptr<TextureValue> own_texture() {
    if (!own || node.texture != own) {
      own = p.texture_copy(node);
      node.texture = own;
    }
    return own;
  }
};

// POV-Ray's Link_Textures: a patterned texture is never part of a layered one.
void refuse_layer_over_pattern(Parser& p, const PToken& k, const std::shared_ptr<const TextureValue>& texture) {
  if (texture && texture->patterned())
    p.fail(k.tok, "'" + std::string(k.tok.text) + "' after a patterned texture would layer over it, which POV-Ray does not allow");
}

// `layer` on top of `below` (POV-Ray layers a second texture over the first).
std::shared_ptr<const TextureValue> layered(Parser& p, const PToken& k, const std::shared_ptr<const TextureValue>& below,
                                            const std::shared_ptr<const TextureValue>& layer) {
  if (!below) return layer;
  if (below->patterned()) p.fail(k.tok, "cannot layer a texture over a patterned texture");
  if (layer->patterned()) p.fail(k.tok, "cannot layer a patterned texture over another texture");
  auto tex = std::make_shared<TextureValue>(*layer);
  for (const Texture& l : below->layers) tex->layers.push_back(l);
  if (below->unsupported && !tex->unsupported) tex->unsupported = below->unsupported;
  return tex;
}

// pigment_item = "pigment" pigment_block ;
void mod_pigment(ModsState& m, const PToken& k) {
  refuse_layer_over_pattern(m.p, k, m.node.texture);
  auto tex = m.own_texture();
  auto pg = m.p.parse_pigment(k, &tex->layers.front().pigment);
  tex->layers.front().pigment = pg->pigment;
  if (pg->unsupported) tex->unsupported = pg->unsupported;
}

// finish_item = "finish" finish_block ;
void mod_finish(ModsState& m, const PToken& k) {
  refuse_layer_over_pattern(m.p, k, m.node.texture);
  auto tex = m.own_texture();
  tex->layers.front().finish = m.p.parse_finish(k, tex->layers.front().finish);
}

// normal_item = "normal" normal_block ;
void mod_normal(ModsState& m, const PToken& k) {
  refuse_layer_over_pattern(m.p, k, m.node.texture);
  auto tex = m.p.texture_copy(m.node);
  NormalValue n = m.p.parse_normal(k, tex->layers.front().normal.get());
  if (n.unsupported) tex->unsupported = n.unsupported;
  tex->layers.front().normal = n.has_normal ? std::make_shared<const NormalDesc>(n.normal) : nullptr;
  m.node.texture = tex;
}

// texture_item = "texture" texture_block ;  a second one is layered on top of the first
void mod_texture(ModsState& m, const PToken& k) { m.node.texture = layered(m.p, k, m.node.texture, m.p.parse_texture(k)); }

// interior_texture_item = "interior_texture" texture_block ;  layered like `texture`
void mod_interior_texture(ModsState& m, const PToken& k) {
  m.node.interior_texture = layered(m.p, k, m.node.interior_texture, m.p.parse_texture(k));
}

// interior_item = "interior" interior_block ;
void mod_interior(ModsState& m, const PToken& k) {
  m.node.interior = m.p.parse_interior(k, m.node.interior.value_or(Interior{}));
}

// material_item = "material" material_block ;
void mod_material(ModsState& m, const PToken& k) {
  auto mat = m.p.parse_material(k);
  if (mat->texture) m.node.texture = mat->texture;
  if (mat->interior) m.node.interior = mat->interior;
}

void mod_no_shadow(ModsState& m, const PToken&) { m.node.flags |= kNoShadow; }
void mod_no_image(ModsState& m, const PToken&) { m.node.flags |= kNoImage; }
void mod_no_reflection(ModsState& m, const PToken&) { m.node.flags |= kNoReflection; }
void mod_no_radiosity(ModsState& m, const PToken&) { m.node.flags |= kNoRadiosity; }
// hollow_item = "hollow" [ bool ] ;
void mod_hollow(ModsState& m, const PToken&) {
  if (m.p.parse_bool_optional()) m.node.flags |= kHollow;
  else m.node.flags &= ~kHollow;
}
void mod_double_illuminate(ModsState& m, const PToken&) {
  if (m.p.parse_bool_optional()) m.node.flags |= kDoubleIlluminate;
  else m.node.flags &= ~kDoubleIlluminate;
}
void mod_inverse(ModsState& m, const PToken&) { m.node.inverse = !m.node.inverse; }

// clip_item = ( "clipped_by" | "bounded_by" ) "{" ( object { object } | "clipped_by" | "bounded_by" ) "}" ;
// The other list's keyword inside shares that list (POV-Ray).
void mod_clip_or_bound(ModsState& m, const PToken& k) {
  Parser& p = m.p;
  const bool clip = is_text(k, "clipped_by");
  p.expect_open(k);
  std::vector<ObjectPtr> list;
  for (;;) {
    PToken c = p.next();
    if (is_text(c, "}")) break;
    if (c.tok.kind == TokenKind::keyword && p.is_object_keyword(c.tok.text)) {
      auto obj = std::make_shared<ObjectNode>(*p.parse_object(c));
      // Stored in the owner's object space: undo the owner's transforms so far, so later
      // transforms (composed by the geometry through the owner) move both together.
      obj->transform = then(obj->transform, Transform{m.node.transform.inv, m.node.transform.m});
      list.push_back(obj);
      continue;
    }
    if (is_text(c, "clipped_by") || is_text(c, "bounded_by")) {
      list = clip ? m.node.bounded_by : m.node.clipped_by;
      continue;
    }
    if (c.tok.kind == TokenKind::end_of_file) p.fail_unclosed(k, c);
    p.fail(c.tok, "expected an object in '" + std::string(k.tok.text) + "', found " + p.describe(c.tok));
  }
  (clip ? m.node.clipped_by : m.node.bounded_by) = list;
}

// Items POV-Ray has that change nothing solidray renders.
void mod_ignored(ModsState& m, const PToken& k) { m.p.warn(k.tok, "'" + std::string(k.tok.text) + "' is ignored by solidray"); }
void mod_split_union(ModsState& m, const PToken&) { m.p.parse_bool_optional(); }
// uv_mapping_item = "uv_mapping" ;  before any texture: the object's textures are evaluated at
// its surface's uv and its transforms do not move them (parse_object_mods marks them at the end).
void mod_uv_mapping(ModsState& m, const PToken& k) {
  if (m.node.texture) m.p.fail(k.tok, "'uv_mapping' must come before the object's texture (POV-Ray: uv_mapping must be specified before texture)");
  m.node.flags |= kUvMapped;
}
// photons_item = "photons" "{" { photon_item } "}" ;  (lang/photons.cpp)
void mod_photons(ModsState& m, const PToken& k) { parse_object_photons(m.p, k, m.node.flags, m.node.photon_spacing); }
void mod_ignored_block(ModsState& m, const PToken& k) {
  m.p.warn(k.tok, "'" + std::string(k.tok.text) + "' block is ignored by solidray");
  m.p.skip_block(k);
}

// One object modifier keyword and what it does.
struct ModifierRule {
  std::string_view keyword;
  void (*apply)(ModsState& m, const PToken& k);
};

// The object modifiers besides transforms and the items of single solids (open, sturm), in the
// order "did you mean" offers them.
constexpr ModifierRule kModifierRules[] = {
    {"inverse", mod_inverse},
    {"pigment", mod_pigment},
    {"finish", mod_finish},
    {"texture", mod_texture},
    {"normal", mod_normal},
    {"interior", mod_interior},
    {"material", mod_material},
    {"no_shadow", mod_no_shadow},
    {"no_image", mod_no_image},
    {"no_reflection", mod_no_reflection},
    {"hollow", mod_hollow},
    {"clipped_by", mod_clip_or_bound},
    {"bounded_by", mod_clip_or_bound},
    {"double_illuminate", mod_double_illuminate},
    {"no_radiosity", mod_no_radiosity},
    {"interior_texture", mod_interior_texture},
    {"photons", mod_photons},
    {"radiosity", mod_ignored_block},
    {"sturm", mod_ignored},
    {"cutaway_textures", mod_ignored},
    {"split_union", mod_split_union},
    {"uv_mapping", mod_uv_mapping},
};

const ModifierRule* find_modifier(std::string_view w) {
  for (const ModifierRule& r : kModifierRules)
    if (r.keyword == w) return &r;
  return nullptr;
}

// Every word that may follow an object's parameters, for "did you mean": the transforms, the
// modifiers, `open` and, in CSG, the objects solidray renders.
std::vector<std::string_view> modifier_candidates(bool csg) {
  std::vector<std::string_view> out = {"translate", "rotate", "scale", "matrix", "transform"};
  for (const ModifierRule& r : kModifierRules) out.push_back(r.keyword);
  out.push_back("open");
  if (!csg) return out;
  for (std::string_view w : solid_keywords())
    if (find_solid_syntax(w)->parse) out.push_back(w);
  for (std::string_view w : kCompoundObjects) out.push_back(w);
  return out;
}

// Reports a word that is no modifier of the object, with the likeliest intended one.
[[noreturn]] void fail_bad_modifier(const ModsState& m, const PToken& k) {
  Parser& p = m.p;
  const std::string_view w = k.tok.text;
  const std::string object(m.keyword.tok.text);
  if (k.tok.kind == TokenKind::identifier && k.sym && m.csg && std::holds_alternative<ObjectPtr>(k.sym->data))
    p.fail(k.tok, "'" + std::string(w) + "' is an object; write 'object { " + std::string(w) + " }' to use it here");
  if (k.tok.kind == TokenKind::end_of_file || is_text(k, "camera") || is_text(k, "global_settings") ||
      is_text(k, "background") || (!m.csg && p.is_object_keyword(w)))
    p.fail_unclosed(m.keyword, k);
  // Finish items written directly in the object are a common slip.
  static const std::vector<std::string_view> kFinishItems = {
      "ambient", "diffuse", "brilliance", "phong", "phong_size", "specular", "roughness", "reflection",
      "emission", "metallic", "conserve_energy"};
  if (k.tok.kind == TokenKind::keyword && std::find(kFinishItems.begin(), kFinishItems.end(), w) != kFinishItems.end())
    p.fail(k.tok, "'" + std::string(w) + "' belongs inside 'finish { }', not directly in '" + object + "'");
  if (k.tok.kind == TokenKind::identifier && !k.sym) {
    const std::string guess = closest_match(w, modifier_candidates(m.csg));
    const std::string finish_guess = guess.empty() ? closest_match(w, kFinishItems) : "";
    p.fail(k.tok, "unknown keyword '" + std::string(w) + "' in '" + object + "'" +
                      (!guess.empty() ? "; did you mean '" + guess + "'?"
                       : !finish_guess.empty() ? "; did you mean '" + finish_guess + "' (inside 'finish { }')?" : ""));
  }
  p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in '" + object +
                    "'; expected an object modifier or '}' to close it (opened at " + at_text(m.keyword.tok.loc) + ")");
}

// A transform item, if one is next: it moves the object and the textures written before it.
bool apply_transform_item(ModsState& m) {
  Transform t;
  if (!m.p.parse_transform_item(&t)) return false;
  m.node.transform = then(m.node.transform, t);
  if (!(m.node.flags & kUvMapped)) {  // uv-mapped textures stay in uv space
    m.node.texture = transform_texture(m.node.texture, t);
    m.node.interior_texture = transform_texture(m.node.interior_texture, t);
    for (auto& part : m.node.part_textures) part = transform_texture(part, t);
  }
  if (m.node.interior) transform_media(m.node.interior->media, t);
  return true;
}

// A surface item of a part of an object (a blob component), read as the object's own:
// texture, pigment, normal or finish.
bool surface_item(Parser& p, const PToken& k, std::shared_ptr<const TextureValue>& texture) {
  using Item = void (*)(ModsState&, const PToken&);
  const std::pair<std::string_view, Item> items[] = {
      {"texture", mod_texture}, {"pigment", mod_pigment}, {"normal", mod_normal}, {"finish", mod_finish}};
  for (const auto& [word, item] : items) {
    if (k.tok.text != word) continue;
    ObjectNode part;
    part.texture = texture;
    ModsState m{p, part, k, false, nullptr};
    item(m, k);
    texture = part.texture;
    return true;
  }
  return false;
}

// object_mods = { transform_item | modifier | solid_item | child_object (CSG only) } "}" ;
void parse_object_mods(Parser& p, ObjectNode& node, const PToken& keyword, bool csg) {
  ModsState m{p, node, keyword, csg, nullptr};
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) {
      if (node.interior_texture && !node.texture)
        p.fail(k.tok, "an 'interior_texture' needs a texture on the object too (POV-Ray: interior texture requires an exterior texture)");
      if (node.flags & kUvMapped) {
        node.texture = uv_mapped(node.texture);
        node.interior_texture = uv_mapped(node.interior_texture);
        for (auto& part : node.part_textures) part = uv_mapped(part);
        node.flags &= ~kUvMapped;  // the builder flags the shapes whose textures use uv
      }
      return;
    }
    if (k.tok.kind == TokenKind::keyword) {
      if (csg && p.is_object_keyword(k.tok.text)) {
        node.children.push_back(p.parse_object(k));
        continue;
      }
      if (node.geom && take_solid_item(p, k, *node.geom)) continue;
      if (const ModifierRule* rule = find_modifier(k.tok.text)) {
        rule->apply(m, k);
        continue;
      }
      p.unget(k);
      if (apply_transform_item(m)) continue;
      p.next();
    }
    fail_bad_modifier(m, k);
  }
}

}  // namespace

bool Parser::parse_part_surface_item(const PToken& k, std::shared_ptr<const TextureValue>& texture) {
  return surface_item(*this, k, texture);
}

namespace {

// csg = ( "union" | "merge" | "intersection" | "difference" ) "{" { object | object_mod } "}" ;
Csg csg_of(std::string_view w) {
  Csg c;
  c.op = w == "union" ? CsgOp::union_op : w == "merge" ? CsgOp::merge_op
       : w == "intersection" ? CsgOp::intersection_op : CsgOp::difference_op;
  return c;
}

// Modifiers of a light placed with object { }: its transforms move the light.
void parse_light_object_mods(Parser& p, ObjectNode& node) {
  LightDesc l = *node.light;
  for (;;) {
    Transform t;
    if (p.parse_transform_item(&t)) {
      transform_light(l, t);
      transform_light_children(node.children, t);
      continue;
    }
    PToken close = p.next();
    if (is_text(close, "}")) break;
    p.fail(close.tok, "unexpected " + p.describe(close.tok) + " in 'object' holding a light_source");
  }
  node.light = std::make_shared<const LightDesc>(l);
}

// light_group = "light_group" "{" { object | transform_item | "global_lights" [ bool ]
//                                 | "photons" "{" ... "}" } "}" ;
// A union whose own lights light only its objects (and the global lights too with global_lights
// on); POV-Ray takes no other object modifier here.
void parse_light_group_items(Parser& p, ObjectNode& node, const PToken& keyword) {
  for (;;) {
    PToken k = p.next();
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::keyword && p.is_object_keyword(k.tok.text)) {
      node.children.push_back(p.parse_object(k));
      continue;
    }
    if (is_text(k, "global_lights")) {
      node.flags = p.parse_bool_optional() ? node.flags | kGlobalLights : node.flags & ~kGlobalLights;
      continue;
    }
    if (is_text(k, "photons")) {
      p.skip_unsupported(k, Skip::block, "light_group");
      continue;
    }
    p.unget(k);
    Transform t;
    if (p.parse_transform_item(&t)) {
      node.transform = then(node.transform, t);
      continue;
    }
    k = p.next();
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'light_group'; expected an object, a light_source, "
                  "a transform, 'global_lights' or '}' to close it (opened at " + at_text(keyword.tok.loc) + ")");
  }
  bool has_light = false, has_object = false;
  for (const auto& c : node.children) (c->light ? has_light : has_object) = true;
  if (!has_light) p.warn(keyword.tok, "no light_source in this light_group: its objects are lit by no light"
                                      " unless it says 'global_lights on' (POV-Ray does the same)");
  else if (!has_object) p.warn(keyword.tok, "no object in this light_group: its lights light nothing");
}

}  // namespace

// object_ref = "object" "{" ( IDENT | IDENT "[" ... "]" | object ) ;  copies the object named
void Parser::parse_object_reference(ObjectNode& node) {
  PToken id = next();
  if (id.tok.kind == TokenKind::keyword && is_object_keyword(id.tok.text)) {
    node = *parse_object(id);
  } else if (id.sym && std::holds_alternative<ObjectPtr>(id.sym->data)) {
    node = *std::get<ObjectPtr>(id.sym->data);
  } else if (id.sym && std::holds_alternative<std::shared_ptr<ArrayValue>>(id.sym->data)) {
    // object { Parts[i] }: an array element holding an object.
    unget(id);
    Value v = parse_expression();
    auto* obj = std::get_if<ObjectPtr>(&v.data);
    if (!obj) fail(id.tok, std::string("this element of '") + std::string(id.tok.text) + "' is a " + type_name(v) + ", not an object");
    node = **obj;
  } else if (id.sym) {
    fail(id.tok, "'" + std::string(id.tok.text) + "' is a " + type_name(*id.sym) + ", not an object");
  } else if (id.tok.kind == TokenKind::identifier) {
    const std::string guess = want_suggestion() ? closest_match(id.tok.text, visible_names()) : "";
    fail(id.tok, "undeclared identifier '" + std::string(id.tok.text) + "'" +
                     (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  } else {
    fail(id.tok, "expected an object identifier after 'object {', found " + describe(id.tok));
  }
}

// object = solid object_mods | csg | "object" object_ref object_mods | light_source
//        | unrendered_solid "{" ... "}" ;
ObjectPtr Parser::parse_object(const PToken& keyword) {
  DepthGuard guard(*this, keyword.tok);
  std::string_view w = keyword.tok.text;
  if (w == "light_source") return parse_light(*this, keyword);
  auto node = std::make_shared<ObjectNode>();
  node->loc = keyword.tok.loc;
  node->keyword = std::string(w);
  if (w == "light_group") {
    expect_open(keyword);
    node->geom = csg_of("union");
    node->flags |= kLightGroup;
    parse_light_group_items(*this, *node, keyword);
    return node;
  }
  const SolidSyntax* solid = find_solid_syntax(w);
  if (solid && !solid->parse) {
    skip_block(keyword);
    node->unsupported = Unsupported{std::string(w), keyword.tok.loc, ""};
    return node;
  }
  expect_open(keyword);
  const bool csg = w == "union" || w == "merge" || w == "intersection" || w == "difference";
  const PToken first = peek();
  if (solid && first.sym && std::holds_alternative<ObjectPtr>(first.sym->data)) {
    // mesh { MyMesh transforms }: POV-Ray takes a declared object of the shape, as `object` does.
    parse_object_reference(*node);
  } else if (solid) {
    node->geom = solid->parse(*this, keyword, *node);
  } else if (csg) {
    node->geom = csg_of(w);
  } else {
    parse_object_reference(*node);
    if (node->light) {
      parse_light_object_mods(*this, *node);
      return node;
    }
  }
  parse_object_mods(*this, *node, keyword, csg);
  if (csg && node->children.size() < 2 && w != "union")
    warn(keyword.tok, "'" + std::string(w) + "' should have at least 2 objects");
  return node;
}

// Reports a use of something solidray cannot render: the object itself, a child, or its texture.
void Parser::check_supported(const ObjectNode& obj, const PToken& at, bool direct) {
  auto report = [&](const Unsupported& u) { unsupported(at.tok, u); };
  if (obj.unsupported) report(*obj.unsupported);
  if (obj.texture && obj.texture->unsupported) report(*obj.texture->unsupported);
  if (obj.interior_texture && obj.interior_texture->unsupported) report(*obj.interior_texture->unsupported);
  for (const auto& c : obj.children) check_supported(*c, at, direct);
  for (const auto& c : obj.clipped_by) check_supported(*c, at, direct);
  for (const auto& c : obj.bounded_by) check_supported(*c, at, direct);
}

void Parser::add_root(ObjectPtr obj, const PToken& at) {
  check_supported(*obj, at, true);
  emit_root(*obj);
}

// A number read for a radiosity setting, which must pass `ok` (POV-Ray's range checks, parse.cpp).
static double radiosity_value(Parser& p, bool (*ok)(double), const char* rule) {
  const PToken at = p.peek();
  const double v = p.parse_float();
  if (!ok(v)) p.fail(at.tok, std::string("radiosity ") + rule);
  return v;
}

// radiosity = "radiosity" "{" { radiosity_item } "}" ;
// radiosity_item = ("brightness" | "error_bound" | "low_error_factor" | "gray_threshold" |
//   "minimum_reuse" | "maximum_reuse" | "pretrace_start" | "pretrace_end" | "adc_bailout" |
//   "max_sample" | "recursion_limit" | "always_sample" | "normal" | "media" | "subsurface") float
//   | ("count" | "nearest_count") float [ "," float ] | ("save_file" | "load_file") string ;
static void parse_radiosity(Parser& p, const PToken& keyword, RadiositySettings& r) {
  p.expect_open(keyword);
  r.enabled = true;
  bool min_set = false, max_set = false;
  auto positive = [](double v) { return v > 0.0; };
  auto unit = [](double v) { return v > 0.0 && v <= 1.0; };
  for (;;) {
    PToken k = p.next();
    const std::string_view w = k.tok.text;
    if (is_text(k, "}")) break;
    if (k.tok.kind == TokenKind::end_of_file) p.fail_unclosed(keyword, k);
    if (w == "brightness") r.brightness = radiosity_value(p, positive, "brightness must be a positive number");
    else if (w == "error_bound") r.error_bound = radiosity_value(p, positive, "error_bound must be a positive number");
    else if (w == "low_error_factor")
      r.low_error_factor = radiosity_value(p, positive, "low_error_factor must be a positive number");
    else if (w == "gray_threshold")
      r.gray_threshold = radiosity_value(p, [](double v) { return v >= 0.0 && v <= 1.0; },
                                         "gray_threshold must be from 0 to 1");
    else if (w == "minimum_reuse") {
      r.minimum_reuse = radiosity_value(p, [](double v) { return v >= 0.0; }, "minimum_reuse cannot be negative");
      min_set = true;
    } else if (w == "maximum_reuse") {
      r.maximum_reuse = radiosity_value(p, positive, "maximum_reuse must be a positive number");
      max_set = true;
    } else if (w == "pretrace_start")
      r.pretrace_start = radiosity_value(p, unit, "pretrace_start must be greater than 0 and at most 1");
    else if (w == "pretrace_end") r.pretrace_end = radiosity_value(p, unit, "pretrace_end must be greater than 0 and at most 1");
    else if (w == "adc_bailout") r.adc_bailout = radiosity_value(p, positive, "adc_bailout must be a positive number");
    else if (w == "max_sample") r.max_sample = p.parse_float();
    else if (w == "recursion_limit")
      r.recursion_limit = int(radiosity_value(p, [](double v) { return int(v) >= 1 && int(v) <= 20; },
                                              "recursion_limit must be from 1 to 20"));
    else if (w == "always_sample") r.always_sample = int(p.parse_float()) != 0;
    else if (w == "normal") r.normal = int(p.parse_float()) != 0;
    else if (w == "media") r.media = int(p.parse_float()) != 0;
    else if (w == "count") {
      r.count = int(radiosity_value(p, [](double v) { return int(v) > 0; }, "count must be a positive number"));
      r.direction_pool = std::max(1600, r.count);
      if (p.accept_symbol(",") || p.starts_value(p.peek()))
        r.direction_pool = int(radiosity_value(p, [](double v) { return v >= 1.0; }, "count's pool size must be positive"));
      if (r.direction_pool < r.count) p.fail(k.tok, "radiosity count cannot be more than its direction pool size");
    } else if (w == "nearest_count") {
      r.nearest_count = int(radiosity_value(p, [](double v) { return int(v) >= 1 && int(v) <= 20; },
                                            "nearest_count must be from 1 to 20"));
      r.nearest_count_pretrace = 0;
      if (p.accept_symbol(",") || p.starts_value(p.peek())) r.nearest_count_pretrace = int(p.parse_float());
      if (r.nearest_count_pretrace < 0 || r.nearest_count_pretrace >= r.nearest_count)
        p.fail(k.tok, "radiosity nearest_count for the adaptive pretrace must be from 0 to below nearest_count");
    } else if (w == "subsurface") {
      if (int(p.parse_float()) != 0) p.unsupported(k.tok, Unsupported{"radiosity subsurface", k.tok.loc, {}});
    } else if (w == "save_file" || w == "load_file") {
      p.parse_string();
      p.warn(k.tok, "'" + std::string(w) + "' in 'radiosity' is ignored, as POV-Ray 3.7 ignores it");
    } else {
      static const std::vector<std::string_view> kItems = {
          "brightness", "count", "error_bound", "gray_threshold", "low_error_factor", "minimum_reuse", "maximum_reuse",
          "nearest_count", "recursion_limit", "max_sample", "adc_bailout", "normal", "media", "pretrace_start",
          "pretrace_end", "always_sample", "subsurface"};
      const std::string guess = closest_match(w, kItems);
      p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'radiosity'" +
                        (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
  }
  if (r.pretrace_end > r.pretrace_start) p.fail(keyword.tok, "radiosity pretrace_end must not exceed pretrace_start");
  // POV-Ray moves whichever reuse bound was not written when the two are too close (parse.cpp).
  if (r.minimum_reuse > r.maximum_reuse * 0.5) {
    if (!min_set) r.minimum_reuse = r.maximum_reuse * 0.5;
    else if (!max_set) r.maximum_reuse = r.minimum_reuse * 2.0;
    else if (r.minimum_reuse >= r.maximum_reuse) p.fail(keyword.tok, "radiosity maximum_reuse must be larger than minimum_reuse");
  }
}

// global_settings = "global_settings" "{" { setting } "}" ;
static void parse_global_settings(Parser& p, const PToken& keyword) {
  p.expect_open(keyword);
  GlobalSettings g = p.global_settings();
  for (;;) {
    PToken k = p.next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) return p.set_global_settings(g);
    if (w == "assumed_gamma") { g.assumed_gamma = p.parse_float(); g.has_assumed_gamma = true; continue; }
    if (w == "max_trace_level") {
      PToken at = p.peek();
      double n = p.parse_float();
      if (n < 1 || n > 256) p.fail(at.tok, "max_trace_level must be between 1 and 256");
      g.max_trace_level = static_cast<int>(n);
      continue;
    }
    if (w == "adc_bailout") { g.adc_bailout = p.parse_float(); continue; }
    if (w == "ambient_light") {
      VecValue c = p.parse_color();
      g.ambient_light = {c.c[0], c.c[1], c.c[2]};
      continue;
    }
    if (w == "noise_generator") { g.noise_generator = std::clamp(int(p.parse_float()), 1, 3); continue; }
    if (w == "number_of_waves") { g.number_of_waves = std::max(1, int(p.parse_float())); continue; }
    if (w == "max_intersections") {
      p.parse_float();
      p.warn(k.tok, "'" + std::string(w) + "' is ignored by solidray");
      continue;
    }
    if (w == "irid_wavelength") {
      const VecValue c = p.parse_color();
      g.irid_wavelength = {c.c[0], c.c[1], c.c[2]};
      continue;
    }
    if (w == "charset") {
      const PToken c = p.next();
      if (is_text(c, "ascii") || is_text(c, "utf8") || is_text(c, "sys")) {
        p.charset() = is_text(c, "ascii") ? 0 : is_text(c, "utf8") ? 1 : 2;
        continue;
      }
      p.fail(c.tok, "expected 'ascii', 'utf8' or 'sys' after 'charset', found " + p.describe(c.tok));
    }
    if (w == "hf_gray_16") { p.parse_bool_optional(); continue; }
    if (w == "radiosity") { parse_radiosity(p, k, g.radiosity); continue; }
    if (w == "photons") { parse_global_photons(p, k, g.photons); continue; }
    if (w == "subsurface" || w == "mm_per_unit")
      { p.skip_unsupported(k, w == "mm_per_unit" ? Skip::value : Skip::block); continue; }
    if (k.tok.kind == TokenKind::end_of_file || p.is_object_keyword(w) || is_text(k, "camera")) p.fail_unclosed(keyword, k);
    static const std::vector<std::string_view> kItems = {"assumed_gamma", "max_trace_level", "adc_bailout",
                                                         "ambient_light", "number_of_waves", "noise_generator",
                                                         "irid_wavelength", "charset", "radiosity", "photons"};
    std::string guess = closest_match(w, kItems);
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in 'global_settings'" +
                      (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

SkySphereValue Parser::parse_sky_sphere(const PToken& keyword) {
  expect_open(keyword);
  SkySphereValue out;
  SkySphere& sky = out.sky;
  if (auto base = block_base()) {
    auto* b = std::get_if<std::shared_ptr<const SkySphereValue>>(&base->data);
    if (!b)
      fail(keyword.tok, "expected a sky_sphere identifier in 'sky_sphere', found a " + std::string(type_name(*base)));
    out = **b;
  }
  for (;;) {
    PToken k = next();
    if (is_text(k, "}")) return out;
    if (k.tok.kind == TokenKind::end_of_file) fail_unclosed(keyword, k);
    if (is_text(k, "pigment")) {
      auto pg = parse_pigment(k);
      // Kept for later: a declared sky_sphere with such a pigment is an error only when placed.
      if (pg->unsupported && !out.unsupported) out.unsupported = pg->unsupported;
      sky.pigments.push_back(pg->pigment);
      continue;
    }
    if (is_text(k, "emission")) {
      VecValue c = parse_color();
      sky.emission = {c.c[0], c.c[1], c.c[2]};
      continue;
    }
    unget(k);
    Transform tr;
    if (parse_transform_item(&tr)) {
      sky.transform = then(sky.transform, tr);
      continue;
    }
    next();
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'sky_sphere'");
  }
}

// statement = object | camera | global_settings | background | ... ;
void Parser::parse_statement() {
  PToken t = next();
  std::string_view w = t.tok.text;
  if (t.tok.kind == TokenKind::end_of_file) return;
  if (t.tok.kind == TokenKind::keyword) {
    if (is_object_keyword(w)) {
      ObjectPtr obj = parse_object(t);
      add_root(obj, t);
      return;
    }
    if (w == "camera") {
      scene_.camera = parse_camera(t);
      return;
    }
    if (w == "global_settings") {
      parse_global_settings(*this, t);
      return;
    }
    if (w == "background") {
      expect_open(t);
      VecValue c = parse_color();
      scene_.background = Color{{c.c[0], c.c[1], c.c[2]}, c.c[3], c.c[4]};
      PToken close = next();
      if (!is_text(close, "}")) fail_unclosed(t, close);
      return;
    }
    if (w == "default") {
      // Old scenes write 'default { ... }' without '#'; POV-Ray 3.7 still accepts it.
      parse_default_block();
      return;
    }
    if (w == "sky_sphere") {
      SkySphereValue sky = parse_sky_sphere(t);
      if (sky.unsupported) return unsupported(t.tok, *sky.unsupported);
      scene_.sky_sphere = sky.sky;
      return;
    }
    if (w == "fog") {
      // fog = "fog" "{" { fog_item } "}" ;
      expect_open(t);
      Fog fog;
      for (;;) {
        PToken k = next();
        const std::string_view fw = k.tok.text;
        if (is_text(k, "}")) break;
        if (k.tok.kind == TokenKind::end_of_file) fail_unclosed(t, k);
        if (fw == "fog_type") {
          PToken at = peek();
          fog.type = int(parse_float());
          if (fog.type != 1 && fog.type != 2) fail(at.tok, "fog_type must be 1 (constant) or 2 (ground fog)");
          continue;
        }
        if (fw == "distance") { fog.distance = parse_float(); continue; }
        if (fw == "fog_offset") { fog.offset = parse_float(); continue; }
        if (fw == "fog_alt") { fog.alt = parse_float(); continue; }
        if (fw == "up") { fog.up = glm::normalize(parse_vector()); continue; }
        // A colour keyword, or a colour identifier / expression such as 'Blue+Gray70'.
        if (fw == "color" || fw == "colour" || fw == "rgb" || fw == "rgbf" || fw == "rgbt" || fw == "rgbft" ||
            (k.sym && std::holds_alternative<VecValue>(k.sym->data))) {
          unget(k);
          VecValue c = parse_color();
          fog.color = Color{{c.c[0], c.c[1], c.c[2]}, c.c[3], c.c[4]};
          continue;
        }
        // Any of the four turbulence items gives the fog a turbulence (POV-Ray's Create_Warp).
        if (fw == "turbulence") { fog.has_turbulence = true; fog.turbulence.amount = parse_vector(); continue; }
        if (fw == "octaves") {
          fog.has_turbulence = true;
          fog.turbulence.octaves = std::clamp(int(parse_float()), 1, 10);
          continue;
        }
        if (fw == "omega") { fog.has_turbulence = true; fog.turbulence.omega = parse_float(); continue; }
        if (fw == "lambda") { fog.has_turbulence = true; fog.turbulence.lambda = parse_float(); continue; }
        if (fw == "turb_depth") { fog.turb_depth = parse_float(); continue; }
        unget(k);
        Transform ignored;  // transforms of a fog do not move its turbulence in POV-Ray
        if (parse_transform_item(&ignored)) continue;
        next();
        fail(k.tok, "unexpected " + describe(k.tok) + " in 'fog'");
      }
      scene_.fogs.push_back(fog);
      return;
    }
    if (w == "media") {
      scene_.atmosphere.push_back(parse_media(*this, t));
      return;
    }
    if (w == "rainbow") {
      scene_.rainbows.push_back(parse_rainbow(*this, t));
      return;
    }
    if (w == "atmosphere") {
      return skip_unsupported(t, Skip::block);
    }
  }
  if (is_text(t, "}") && pending_closers_ > 0) {
    pending_closers_--;  // closes a block an earlier error left open; already reported
    brace_depth_ = std::max(brace_depth_, 0);
    return;
  }
  if (is_text(t, ";")) {
    warn(t.tok, "stray ';' ignored");
    return;
  }
  if (t.tok.kind == TokenKind::identifier && t.sym) {
    if (std::holds_alternative<ObjectPtr>(t.sym->data))
      fail(t.tok, "'" + std::string(w) + "' is an object; write 'object { " + std::string(w) + " }' to place it in the scene");
    fail(t.tok, "'" + std::string(w) + "' is a " + type_name(*t.sym) + " and cannot start a statement");
  }
  if (t.tok.kind == TokenKind::identifier) {
    std::vector<std::string_view> cands(std::begin(kStatements), std::end(kStatements));
    for (std::string_view s : solid_keywords())
      if (!find_solid_syntax(s)->parse) cands.push_back(s);
    std::string guess = closest_match(w, cands);
    if (guess.empty() && want_suggestion()) guess = closest_match(w, visible_names());
    fail(t.tok, "unknown keyword '" + std::string(w) + "'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
  fail(t.tok, "expected an object, camera, light_source or global_settings, found " + describe(t.tok));
}

}  // namespace solidray
