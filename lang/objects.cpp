// Scene statements and objects: camera, light_source, global_settings, background, the primitives,
// CSG, object { IDENT } and the object modifiers.
#include "lang/expressions.h"
#include "lang/patterns.h"

#include <algorithm>
#include <cmath>

namespace solidray {

// lang/primitives.cpp: the parameters of cylinder, cone, disc, torus, quadric, triangle,
// smooth_triangle, polygon, mesh and mesh2.
bool parse_primitive(Parser& p, const PToken& keyword, ObjectNode& node);

namespace {

constexpr std::string_view kSupportedShapes[] = {
    "sphere", "box", "plane", "cylinder", "cone", "disc", "torus", "quadric", "poly", "cubic", "quartic", "polynomial",
    "triangle", "smooth_triangle", "polygon", "mesh", "mesh2", "union", "merge", "intersection", "difference", "object",
    "light_source"};
// Shapes POV-Ray has and solidray does not render yet: parsed as balanced blocks.
constexpr std::string_view kUnsupportedShapes[] = {
    "lathe", "sor", "prism", "superellipsoid", "blob", "height_field", "isosurface",
    "parametric", "julia_fractal", "text", "bicubic_patch", "sphere_sweep", "ovus"};
// Object modifiers, for "did you mean".
constexpr std::string_view kModifiers[] = {
    "translate", "rotate", "scale", "matrix", "transform", "inverse", "pigment", "finish", "texture", "normal",
    "interior", "material", "no_shadow", "no_image", "no_reflection", "hollow", "clipped_by", "bounded_by",
    "double_illuminate", "no_radiosity", "interior_texture", "photons", "radiosity", "sturm", "cutaway_textures",
    "split_union", "uv_mapping", "open"};
constexpr std::string_view kStatements[] = {"camera", "light_source", "global_settings", "background",
                                            "sky_sphere", "fog", "rainbow", "media", "atmosphere", "sphere",
                                            "box", "plane", "union", "merge", "intersection", "difference",
                                            "object"};

template <size_t N>
bool in(const std::string_view (&list)[N], std::string_view w) {
  return std::find(std::begin(list), std::end(list), w) != std::end(list);
}

std::string at_text(const SourceLoc& l) { return std::to_string(l.line) + ":" + std::to_string(l.col); }

}  // namespace

bool Parser::is_object_keyword(std::string_view w) const { return in(kSupportedShapes, w) || in(kUnsupportedShapes, w); }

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
    PToken n = next();  // runs a directive or macro call first (transforms.inc's #if inside 'transform {')
    unget(n);
    if (n.sym && std::holds_alternative<std::shared_ptr<const Transform>>(n.sym->data)) {
      next();
      t = then(t, *std::get<std::shared_ptr<const Transform>>(n.sym->data));
      continue;
    }
    if (accept_keyword("inverse")) {
      t = Transform{t.inv, t.m};
      continue;
    }
    if (parse_transform_item(&t)) continue;
    PToken close = next();
    if (is_text(close, "}")) return t;
    fail_unclosed(keyword, close);
  }
}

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
    if (is_text(k, "}")) return c;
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
      if (w == "mesh_camera") { skip_unsupported(k, Skip::block, "camera type"); continue; }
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
      if (w == "aperture" || w == "focal_point" || w == "blur_samples" || w == "confidence" || w == "variance") {
        skip_unsupported(k, Skip::value, "focal blur"); continue;
      }
      if (w == "normal") {
        NormalValue n = parse_normal(k);
        if (n.unsupported || n.has_normal) skip_unsupported(k, Skip::nothing, "camera");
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
        "translate", "rotate", "scale", "matrix", "transform"};
    std::string guess = closest_match(w, kItems);
    fail(k.tok, "unexpected " + describe(k.tok) + " in 'camera'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
}

namespace {

// Moves a light by a transform (lights have no object space of their own).
void transform_light(LightDesc& l, const Transform& t) {
  l.position = apply_point(t.m, l.position);
  l.point_at = apply_point(t.m, l.point_at);
  l.area_axis1 = apply_vector(t.m, l.area_axis1);
  l.area_axis2 = apply_vector(t.m, l.area_axis2);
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
      if (w == "spotlight") {
        l.kind = LightKind::spotlight;
        l.radius = 30.0, l.falloff = 45.0, l.tightness = 0.0;
        continue;
      }
      if (w == "cylinder") {
        l.kind = LightKind::cylinder;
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
      if (w == "shadowless") { l.shadowless = true; continue; }
      if (w == "point_at") { l.point_at = p.parse_vector(); continue; }
      if (w == "radius") { l.radius = p.parse_float(); continue; }
      if (w == "falloff") { l.falloff = p.parse_float(); continue; }
      if (w == "tightness") { l.tightness = p.parse_float(); continue; }
      if (w == "fade_distance") { l.fade_distance = p.parse_float(); continue; }
      if (w == "fade_power") { l.fade_power = p.parse_float(); continue; }
      if (w == "media_interaction" || w == "media_attenuation") {
        p.parse_bool_optional();
        continue;
      }
      if (w == "projected_through" || w == "photons")
        { p.skip_unsupported(k, Skip::block, "light_source"); continue; }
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

// object_mods = { transform_item | material_item | flag | "clipped_by" block | "bounded_by" block
//               | child_object (CSG only) } "}" ;
static void parse_object_mods(Parser& p, ObjectNode& node, const PToken& keyword, bool csg) {
  // The texture this object owns alone (made by an earlier item here): later pigment and finish
  // items change it in place instead of copying it again.
  std::shared_ptr<TextureValue> own;
  auto own_texture = [&]() {
    if (!own || node.texture != own) {
      own = p.texture_copy(node);
      node.texture = own;
    }
    return own;
  };
  for (;;) {
    PToken k = p.next();
    std::string_view w = k.tok.text;
    if (is_text(k, "}")) {
      if (node.interior_texture && !node.texture)
        p.fail(k.tok, "an 'interior_texture' needs a texture on the object too (POV-Ray: interior texture requires an exterior texture)");
      return;
    }
    if (k.tok.kind == TokenKind::keyword) {
      if (csg && p.is_object_keyword(w)) {
        ObjectPtr child = p.parse_object(k);
        node.children.push_back(child);
        continue;
      }
      if ((w == "pigment" || w == "finish" || w == "normal") && node.texture && node.texture->patterned())
        p.fail(k.tok, "'" + std::string(w) + "' after a patterned texture would layer over it, which POV-Ray does not allow");
      if (w == "pigment") {
        auto tex = own_texture();
        auto pg = p.parse_pigment(k, &tex->layers.front().pigment);
        tex->layers.front().pigment = pg->pigment;
        if (pg->unsupported) tex->unsupported = pg->unsupported;
        continue;
      }
      if (w == "finish") {
        auto tex = own_texture();
        tex->layers.front().finish = p.parse_finish(k, tex->layers.front().finish);
        continue;
      }
      if (w == "normal") {
        auto tex = p.texture_copy(node);
        NormalValue n = p.parse_normal(k, tex->layers.front().normal.get());
        if (n.unsupported) tex->unsupported = n.unsupported;
        tex->layers.front().normal = n.has_normal ? std::make_shared<const NormalDesc>(n.normal) : nullptr;
        node.texture = tex;
        continue;
      }
      if (w == "texture") {
        auto t = p.parse_texture(k);
        if (!node.texture) {
          node.texture = t;
        } else {
          // POV-Ray's Link_Textures: a patterned texture is never part of a layered one.
          if (node.texture->patterned()) p.fail(k.tok, "cannot layer a texture over a patterned texture");
          if (t->patterned()) p.fail(k.tok, "cannot layer a patterned texture over another texture");
          // A second texture is layered on top of the first.
          auto tex = std::make_shared<TextureValue>(*t);
          for (const Texture& layer : node.texture->layers) tex->layers.push_back(layer);
          if (node.texture->unsupported && !tex->unsupported) tex->unsupported = node.texture->unsupported;
          node.texture = tex;
        }
        continue;
      }
      if (w == "interior") {
        node.interior = p.parse_interior(k, node.interior.value_or(Interior{}));
        continue;
      }
      if (w == "material") {
        auto m = p.parse_material(k);
        if (m->texture) node.texture = m->texture;
        if (m->interior) node.interior = m->interior;
        continue;
      }
      if (w == "no_shadow") { node.flags |= kNoShadow; continue; }
      if (w == "no_image") { node.flags |= kNoImage; continue; }
      if (w == "no_reflection") { node.flags |= kNoReflection; continue; }
      if (w == "hollow") {
        if (p.parse_bool_optional()) node.flags |= kHollow;
        else node.flags &= ~kHollow;
        continue;
      }
      if (w == "inverse") { node.inverse = !node.inverse; continue; }
      if (w == "open" && node.geom) {
        if (auto* c = std::get_if<Cylinder>(&*node.geom)) { c->open = true; continue; }
        if (auto* c = std::get_if<Cone>(&*node.geom)) { c->open = true; continue; }
      }
      if (w == "clipped_by" || w == "bounded_by") {
        p.expect_open(k);
        std::vector<ObjectPtr> list;
        for (;;) {
          PToken c = p.next();
          if (is_text(c, "}")) break;
          if (c.tok.kind == TokenKind::keyword && p.is_object_keyword(c.tok.text)) {
            auto obj = std::make_shared<ObjectNode>(*p.parse_object(c));
            // Stored in the owner's object space: undo the owner's transforms so far, so later
            // transforms (composed by the geometry through the owner) move both together.
            obj->transform = then(obj->transform, Transform{node.transform.inv, node.transform.m});
            list.push_back(obj);
            continue;
          }
          if (is_text(c, "clipped_by") || is_text(c, "bounded_by")) {
            list = w == "clipped_by" ? node.bounded_by : node.clipped_by;
            continue;
          }
          if (c.tok.kind == TokenKind::end_of_file) p.fail_unclosed(k, c);
          p.fail(c.tok, "expected an object in '" + std::string(w) + "', found " + p.describe(c.tok));
        }
        (w == "clipped_by" ? node.clipped_by : node.bounded_by) = list;
        continue;
      }
      if (w == "sturm" && node.geom && (std::holds_alternative<Polynomial>(*node.geom) || std::holds_alternative<Torus>(*node.geom)))
        continue;  // roots are always isolated robustly (POV-Ray's Sturm sequences ask for the same)
      if (w == "double_illuminate" || w == "no_radiosity" || w == "sturm" || w == "cutaway_textures" ||
          w == "uv_mapping") {
        p.warn(k.tok, "'" + std::string(w) + "' is ignored by solidray");
        continue;
      }
      if (w == "split_union") {
        p.parse_bool_optional();
        continue;
      }
      if (w == "photons" || w == "radiosity") {
        p.warn(k.tok, "'" + std::string(w) + "' block is ignored by solidray");
        p.skip_block(k);
        continue;
      }
      if (w == "interior_texture") {
        auto t = p.parse_texture(k);
        if (!node.interior_texture) {
          node.interior_texture = t;
        } else {
          // Layered like `texture`: the new one on top.
          if (node.interior_texture->patterned()) p.fail(k.tok, "cannot layer a texture over a patterned texture");
          if (t->patterned()) p.fail(k.tok, "cannot layer a patterned texture over another texture");
          auto tex = std::make_shared<TextureValue>(*t);
          for (const Texture& layer : node.interior_texture->layers) tex->layers.push_back(layer);
          if (node.interior_texture->unsupported && !tex->unsupported) tex->unsupported = node.interior_texture->unsupported;
          node.interior_texture = tex;
        }
        continue;
      }
      p.unget(k);
      Transform t;
      if (p.parse_transform_item(&t)) {
        // Transforms move the object and the texture written before them.
        node.transform = then(node.transform, t);
        node.texture = transform_texture(node.texture, t);
        node.interior_texture = transform_texture(node.interior_texture, t);
        continue;
      }
      p.next();
    }
    if (k.tok.kind == TokenKind::identifier && k.sym && csg && std::holds_alternative<ObjectPtr>(k.sym->data))
      p.fail(k.tok, "'" + std::string(w) + "' is an object; write 'object { " + std::string(w) + " }' to use it here");
    if (k.tok.kind == TokenKind::end_of_file || is_text(k, "camera") || is_text(k, "global_settings") ||
        is_text(k, "background") || (!csg && p.is_object_keyword(w)))
      p.fail_unclosed(keyword, k);
    std::vector<std::string_view> cands(std::begin(kModifiers), std::end(kModifiers));
    if (csg) cands.insert(cands.end(), std::begin(kSupportedShapes), std::end(kSupportedShapes));
    // Finish and pigment items written directly in the object are a common slip.
    static const std::vector<std::string_view> kFinishItems = {
        "ambient", "diffuse", "brilliance", "phong", "phong_size", "specular", "roughness", "reflection",
        "emission", "metallic", "conserve_energy"};
    if (k.tok.kind == TokenKind::keyword &&
        std::find(kFinishItems.begin(), kFinishItems.end(), w) != kFinishItems.end())
      p.fail(k.tok, "'" + std::string(w) + "' belongs inside 'finish { }', not directly in '" +
                        std::string(keyword.tok.text) + "'");
    std::string guess = (k.tok.kind == TokenKind::identifier && !k.sym) ? closest_match(w, cands) : "";
    std::string finish_guess = (k.tok.kind == TokenKind::identifier && !k.sym && guess.empty())
                                   ? closest_match(w, kFinishItems) : "";
    if (k.tok.kind == TokenKind::identifier && !k.sym)
      p.fail(k.tok, "unknown keyword '" + std::string(w) + "' in '" + std::string(keyword.tok.text) + "'" +
                        (!guess.empty() ? "; did you mean '" + guess + "'?"
                         : !finish_guess.empty() ? "; did you mean '" + finish_guess + "' (inside 'finish { }')?" : ""));
    p.fail(k.tok, "unexpected " + p.describe(k.tok) + " in '" + std::string(keyword.tok.text) +
                      "'; expected an object modifier or '}' to close it (opened at " + at_text(keyword.tok.loc) + ")");
  }
}

// object = sphere | box | plane | csg | "object" "{" ( IDENT | object ) object_mods | light_source
//        | unsupported_shape "{" ... "}" ;
ObjectPtr Parser::parse_object(const PToken& keyword) {
  DepthGuard guard(*this, keyword.tok);
  std::string_view w = keyword.tok.text;
  if (w == "light_source") return parse_light(*this, keyword);
  auto node = std::make_shared<ObjectNode>();
  node->loc = keyword.tok.loc;
  node->keyword = std::string(w);
  if (in(kUnsupportedShapes, w)) {
    skip_block(keyword);
    node->unsupported = Unsupported{std::string(w), keyword.tok.loc, ""};
    return node;
  }
  expect_open(keyword);
  bool csg = false;
  if (w == "sphere") {
    // sphere = "sphere" "{" vector "," float object_mods ;
    Sphere s;
    s.center = parse_vector();
    if (!accept_symbol(",") && !starts_value(peek())) expect_symbol(",", "after the centre of 'sphere'");
    s.radius = parse_float();
    node->geom = s;
  } else if (w == "box") {
    // box = "box" "{" vector "," vector object_mods ;  corners sorted per axis
    Vec3 a = parse_vector();
    if (!accept_symbol(",") && !starts_value(peek())) expect_symbol(",", "between the corners of 'box'");
    Vec3 b = parse_vector();
    node->geom = Box{glm::min(a, b), glm::max(a, b)};
  } else if (w == "plane") {
    // plane = "plane" "{" vector "," float object_mods ;  normal normalised, distance kept
    PToken at = peek();
    Vec3 n = parse_vector();
    if (!accept_symbol(",") && !starts_value(peek())) expect_symbol(",", "after the normal of 'plane'");
    double d = parse_float();
    double len = glm::length(n);
    if (len == 0.0) fail(at.tok, "the normal of 'plane' is the zero vector");
    node->geom = Plane{n / len, d};
  } else if (parse_primitive(*this, keyword, *node)) {
    // read by parse_primitive
  } else if (w == "union" || w == "merge" || w == "intersection" || w == "difference") {
    // csg = ( "union" | "merge" | "intersection" | "difference" ) "{" { object | object_mod } "}" ;
    Csg c;
    c.op = w == "union" ? CsgOp::union_op : w == "merge" ? CsgOp::merge_op
         : w == "intersection" ? CsgOp::intersection_op : CsgOp::difference_op;
    node->geom = c;
    csg = true;
  } else if (w == "object") {
    PToken id = next();
    if (id.tok.kind == TokenKind::keyword && is_object_keyword(id.tok.text)) {
      ObjectPtr inner = parse_object(id);
      *node = *inner;
    } else if (id.sym && std::holds_alternative<ObjectPtr>(id.sym->data)) {
      *node = *std::get<ObjectPtr>(id.sym->data);
    } else if (id.sym && std::holds_alternative<std::shared_ptr<ArrayValue>>(id.sym->data)) {
      // object { Parts[i] }: an array element holding an object.
      unget(id);
      Value v = parse_expression();
      auto* obj = std::get_if<ObjectPtr>(&v.data);
      if (!obj) fail(id.tok, std::string("this element of '") + std::string(id.tok.text) + "' is a " + type_name(v) + ", not an object");
      *node = **obj;
    } else if (id.sym) {
      fail(id.tok, "'" + std::string(id.tok.text) + "' is a " + type_name(*id.sym) + ", not an object");
    } else if (id.tok.kind == TokenKind::identifier) {
      std::vector<std::string_view> names = visible_names();
      std::string guess = closest_match(id.tok.text, names);
      fail(id.tok, "undeclared identifier '" + std::string(id.tok.text) + "'" +
                       (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    } else {
      fail(id.tok, "expected an object identifier after 'object {', found " + describe(id.tok));
    }
    if (node->light) {
      // Modifiers of a light object move the light.
      LightDesc l = *node->light;
      for (;;) {
        Transform t;
        if (parse_transform_item(&t)) {
          transform_light(l, t);
          transform_light_children(node->children, t);
          continue;
        }
        PToken close = next();
        if (is_text(close, "}")) break;
        fail(close.tok, "unexpected " + describe(close.tok) + " in 'object' holding a light_source");
      }
      node->light = std::make_shared<const LightDesc>(l);
      return node;
    }
    csg = node->geom && std::holds_alternative<Csg>(*node->geom) && false;
  }
  parse_object_mods(*this, *node, keyword, csg);
  if (csg) {
    auto& c = std::get<Csg>(*node->geom);
    (void)c;
    if (node->children.size() < 2 && w != "union")
      warn(keyword.tok, "'" + std::string(w) + "' should have at least 2 objects");
  }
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
    if (w == "charset") { p.next(); continue; }
    if (w == "hf_gray_16") { p.parse_bool_optional(); continue; }
    if (w == "radiosity" || w == "photons" || w == "subsurface" || w == "mm_per_unit")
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
        if (fw == "turbulence" || fw == "turb_depth" || fw == "octaves" || fw == "omega" || fw == "lambda")
          { skip_unsupported(k, Skip::value, "fog"); continue; }
        unget(k);
        Transform ignored;  // transforms of a fog move its (unsupported) turbulence only
        if (parse_transform_item(&ignored)) continue;
        next();
        fail(k.tok, "unexpected " + describe(k.tok) + " in 'fog'");
      }
      scene_.fogs.push_back(fog);
      return;
    }
    if (w == "rainbow" || w == "media" || w == "atmosphere") {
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
    for (auto s : kUnsupportedShapes) cands.push_back(s);
    std::string guess = closest_match(w, cands);
    if (guess.empty()) guess = closest_match(w, visible_names());
    fail(t.tok, "unknown keyword '" + std::string(w) + "'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
  fail(t.tok, "expected an object, camera, light_source or global_settings, found " + describe(t.tok));
}

}  // namespace solidray
