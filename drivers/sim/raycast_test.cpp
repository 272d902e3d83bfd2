// Ray-primitive intersection (reference API) and the tiled image caster against it.
#include "drivers/sim/raycast.hpp"

#include <cstring>
#include <gtest/gtest.h>

#include <cmath>

namespace att::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

Ray ray(Eigen::Vector3d o, Eigen::Vector3d d) { return Ray{o, d}; }

TEST(Raycast, BoxFrontFaceDistanceNormalUv) {
  Box b;
  b.pose = Eigen::Isometry3d(Eigen::Translation3d(3, 0, 1));
  b.half_extents_m = Eigen::Vector3d(0.5, 1, 0.25);
  Hit h;
  ASSERT_TRUE(intersect(b, ray({0, 0, 1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2.5, 1e-12);
  EXPECT_TRUE(h.point.isApprox(Eigen::Vector3d(2.5, 0, 1)));
  EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_EQ(h.part, kFaceNegX);
  EXPECT_EQ(h.material, &b.material);
  EXPECT_NEAR(h.u, 0.5, 1e-12);
  EXPECT_NEAR(h.v, 0.5, 1e-12);
  // viewer's right on the -x face is world -y: u grows towards -y; v grows downwards
  ASSERT_TRUE(intersect(b, ray({0, -0.5, 1.125}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.u, 0.75, 1e-12);
  EXPECT_NEAR(h.v, 0.25, 1e-12);
  // t is in units of |direction|
  ASSERT_TRUE(intersect(b, ray({0, 0, 1}, {2, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 1.25, 1e-12);
  // misses: beside, behind, beyond t_max
  EXPECT_FALSE(intersect(b, ray({0, 1.2, 1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_FALSE(intersect(b, ray({0, 0, 1}, {-1, 0, 0}), 0, kInf, h));
  EXPECT_FALSE(intersect(b, ray({0, 0, 1}, {1, 0, 0}), 0, 2.0, h));
}

TEST(Raycast, RotatedBoxAndInside) {
  Box b;
  b.pose = Eigen::Translation3d(2, 2, 0) * Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ());
  b.half_extents_m = Eigen::Vector3d(0.5, 0.5, 0.5);
  Hit h;
  // along the diagonal towards the centre: hits the corner edge region at distance
  // |(2,2)| - 0.5*sqrt(2)... the 45-degree box shows a face to a ray along +x
  ASSERT_TRUE(intersect(b, ray({0, 2, 0}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2 - 0.5 * std::sqrt(2.0), 1e-9);
  ASSERT_TRUE(intersect(b, ray({0, 2.2, 0}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.normal.dot(Eigen::Vector3d(-1, 1, 0).normalized()), 1.0, 1e-9);
  // from inside: the exit face, outward normal
  ASSERT_TRUE(intersect(b, ray({2, 2, 0}, {0, 0, 1}), 0, kInf, h));
  EXPECT_NEAR(h.t, 0.5, 1e-12);
  EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_EQ(h.part, kFacePosZ);
}

TEST(Raycast, CylinderSideCapsAndCapsule) {
  Cylinder c;
  c.a_m = Eigen::Vector3d(2, 0, 0);
  c.b_m = Eigen::Vector3d(2, 0, 1);
  c.radius_m = 0.2;
  Hit h;
  ASSERT_TRUE(intersect(c, ray({0, 0, 0.5}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 1.8, 1e-12);
  EXPECT_EQ(h.part, kCylSide);
  EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_NEAR(h.v, 0.5, 1e-12);
  // grazing at y = 0.1: t = 2 - sqrt(0.04 - 0.01)
  ASSERT_TRUE(intersect(c, ray({0, 0.1, 0.5}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2 - std::sqrt(0.03), 1e-12);
  // flat cap from above
  ASSERT_TRUE(intersect(c, ray({2.1, 0, 3}, {0, 0, -1}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2.0, 1e-12);
  EXPECT_EQ(h.part, kCylEndB);
  EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  // above the end, beside: miss for a cylinder, hit for a capsule
  EXPECT_FALSE(intersect(c, ray({0, 0, 1.1}, {1, 0, 0}), 0, kInf, h));
  c.capped_spheres = true;
  ASSERT_TRUE(intersect(c, ray({0, 0, 1.1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2 - std::sqrt(0.04 - 0.01), 1e-12);
  EXPECT_EQ(h.part, kCylEndB);
  ASSERT_TRUE(intersect(c, ray({2, 0, 3}, {0, 0, -1}), 0, kInf, h));
  EXPECT_NEAR(h.t, 1.8, 1e-12);  // sphere top at z = 1.2
  EXPECT_FALSE(intersect(c, ray({0, 0.25, 0.5}, {1, 0, 0}), 0, kInf, h));
  // slanted limb
  Cylinder arm;
  arm.a_m = Eigen::Vector3d(1, -0.5, 1);
  arm.b_m = Eigen::Vector3d(1, 0.5, 1.5);
  arm.radius_m = 0.05;
  arm.capped_spheres = true;
  ASSERT_TRUE(intersect(arm, ray({0, 0, 1.25}, {1, 0, 0}), 0, kInf, h));
  // distance from the axis at the hit point equals the radius
  const Eigen::Vector3d ax = (arm.b_m - arm.a_m).normalized();
  const Eigen::Vector3d w = h.point - arm.a_m;
  EXPECT_NEAR((w - w.dot(ax) * ax).norm(), 0.05, 1e-9);
}

// The label's centre (u = 0.5) faces texture_front: by default world +x (seen from the
// origin, a can at x = 2 shows its seam), turned towards the viewer it shows the centre.
TEST(Raycast, CylinderLabelCentreFacesTextureFront) {
  Cylinder c;
  c.a_m = Eigen::Vector3d(2, 0, 0);
  c.b_m = Eigen::Vector3d(2, 0, 0.12);
  c.radius_m = 0.033;
  Hit h;
  ASSERT_TRUE(intersect(c, ray({0, 0, 0.06}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(std::min(h.u, 1.0 - h.u), 0.0, 1e-9);  // the seam faces the origin
  c.texture_front = Eigen::Vector3d(-1, 0, 0);
  ASSERT_TRUE(intersect(c, ray({0, 0, 0.06}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.u, 0.5, 1e-9);
  c.texture_front = Eigen::Vector3d(0, -1, 0);  // a quarter turn: u moves by 0.25
  ASSERT_TRUE(intersect(c, ray({0, 0, 0.06}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(std::abs(h.u - 0.5), 0.25, 1e-9);
}

TEST(Raycast, EllipsoidAlongAxesAndNormal) {
  Ellipsoid e;
  e.pose = Eigen::Translation3d(3, 0, 1) * Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  e.radii_m = Eigen::Vector3d(0.1, 0.3, 0.5);  // after the 90 deg yaw: world x extent 0.3
  Hit h;
  ASSERT_TRUE(intersect(e, ray({0, 0, 1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_NEAR(h.t, 2.7, 1e-9);
  EXPECT_TRUE(h.normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-9));
  EXPECT_TRUE(h.local.isApprox(Eigen::Vector3d(0, 0.3, 0), 1e-9));
  ASSERT_TRUE(intersect(e, ray({3, 0, 3}, {0, 0, -1}), 0, kInf, h));
  EXPECT_NEAR(h.t, 1.5, 1e-9);
  // off-axis: normal is the normalised gradient of the implicit function
  ASSERT_TRUE(intersect(e, ray({0, 0.05, 1.2}, {1, 0, 0}), 0, kInf, h));
  const Eigen::Vector3d q = h.local;
  const Eigen::Vector3d g = e.pose.rotation() * q.cwiseQuotient(e.radii_m.cwiseProduct(e.radii_m));
  EXPECT_TRUE(h.normal.isApprox(g.normalized(), 1e-9));
  EXPECT_NEAR((q.cwiseQuotient(e.radii_m)).norm(), 1.0, 1e-9);
  EXPECT_FALSE(intersect(e, ray({0, 0.2, 1}, {1, 0, 0}), 0, kInf, h));
}

TEST(Raycast, FloorPlane) {
  Material m;
  Hit h;
  ASSERT_TRUE(intersect_floor(m, ray({0, 0, 1.5}, {1, 0, -0.5}), 0, kInf, h));
  EXPECT_NEAR(h.t, 3.0, 1e-12);
  EXPECT_TRUE(h.point.isApprox(Eigen::Vector3d(3, 0, 0)));
  EXPECT_EQ(h.kind, PrimitiveKind::kFloor);
  EXPECT_FALSE(intersect_floor(m, ray({0, 0, 1.5}, {1, 0, 0.1}), 0, kInf, h));
  EXPECT_FALSE(intersect_floor(m, ray({0, 0, -1}, {0, 0, -1}), 0, kInf, h));
}

TEST(Raycast, SceneNearestHit) {
  Scene s;
  Box wall;
  wall.pose = Eigen::Isometry3d(Eigen::Translation3d(5, 0, 1));
  wall.half_extents_m = Eigen::Vector3d(0.05, 5, 1);
  s.boxes.push_back(wall);
  Cylinder c;
  c.a_m = Eigen::Vector3d(3, 0, 0);
  c.b_m = Eigen::Vector3d(3, 0, 2);
  c.radius_m = 0.1;
  s.cylinders.push_back(c);
  Hit h;
  ASSERT_TRUE(intersect(s, ray({0, 0, 1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_EQ(h.kind, PrimitiveKind::kCylinder);
  EXPECT_EQ(h.index, 0);
  EXPECT_NEAR(h.t, 2.9, 1e-12);
  ASSERT_TRUE(intersect(s, ray({0, 0.5, 1}, {1, 0, 0}), 0, kInf, h));
  EXPECT_EQ(h.kind, PrimitiveKind::kBox);
  EXPECT_NEAR(h.t, 4.95, 1e-12);
  ASSERT_TRUE(intersect(s, ray({0, 0.5, 1}, {1, 0, -0.5}), 0, kInf, h));
  EXPECT_EQ(h.kind, PrimitiveKind::kFloor);
}

TEST(Raycast, FaceTextureMapping) {
  Texture tex;  // 2 x 2: top-left red, top-right green, bottom-left blue, bottom-right white
  tex.width = 2;
  tex.height = 2;
  tex.bgr = {0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255};
  Ellipsoid head;
  head.pose = Eigen::Translation3d(2, 0, 1.6) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());  // faces -x
  head.radii_m = Eigen::Vector3d(0.1, 0.08, 0.12);
  head.material.colour = {10, 20, 30};  // hair
  head.skin = {100, 110, 120};
  head.face_texture = &tex;
  Hit h;
  // viewer's upper left (world +y, +z) is the photo's top-left
  ASSERT_TRUE(intersect(head, ray({0, 0.04, 1.65}, {1, 0, 0}), 0, kInf, h));
  SurfaceSample s = sample_surface(h);
  EXPECT_GT(s.r, 200);
  EXPECT_LT(s.g, 60);
  ASSERT_TRUE(intersect(head, ray({0, -0.04, 1.55}, {1, 0, 0}), 0, kInf, h));
  s = sample_surface(h);
  EXPECT_GT(s.b, 200);
  EXPECT_GT(s.g, 200);
  // below the face crop (|z| > 0.11): skin; from behind: hair
  ASSERT_TRUE(intersect(head, ray({0, 0, 1.6 - 0.115}, {1, 0, 0}), 0, kInf, h));
  s = sample_surface(h);
  EXPECT_FLOAT_EQ(s.b, 100);
  ASSERT_TRUE(intersect(head, ray({4, 0, 1.6}, {-1, 0, 0}), 0, kInf, h));
  s = sample_surface(h);
  EXPECT_FLOAT_EQ(s.b, 10);
  EXPECT_FLOAT_EQ(s.r, 30);
  EXPECT_NEAR(s.nir, 0.15f + 0.85f * (0.114f * 10 + 0.587f * 20 + 0.299f * 30) / 255.f, 1e-5);
}

// The accelerated caster agrees with brute-force double-precision casting.
TEST(Raycast, ImageCasterMatchesReference) {
  Scene s;
  for (int i = 0; i < 4; ++i) {
    Box b;
    b.pose = Eigen::Translation3d(3 + 0.7 * i, -1 + 0.6 * i, 0.5 + 0.2 * i) *
             Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(0.2, 0.3, 1).normalized());
    b.half_extents_m = Eigen::Vector3d(0.2 + 0.1 * i, 0.3, 0.25);
    s.boxes.push_back(b);
    Cylinder c;
    c.a_m = Eigen::Vector3d(2 + 0.5 * i, 1 - 0.5 * i, 0.2);
    c.b_m = Eigen::Vector3d(2.3 + 0.5 * i, 0.8 - 0.5 * i, 1.4 + 0.1 * i);
    c.radius_m = 0.04 + 0.03 * i;
    c.capped_spheres = i % 2 == 0;
    s.cylinders.push_back(c);
    Ellipsoid e;
    e.pose = Eigen::Translation3d(2.5 + 0.4 * i, 0.5 * i - 0.6, 1.3) * Eigen::AngleAxisd(0.5 * i, Eigen::Vector3d::UnitZ());
    e.radii_m = Eigen::Vector3d(0.1, 0.15, 0.2);
    s.ellipsoids.push_back(e);
  }
  Box wall;  // the camera is inside a big box "room" too: inside surfaces
  wall.pose = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.5));
  wall.half_extents_m = Eigen::Vector3d(8, 8, 3);
  s.boxes.push_back(wall);
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()).toRotationMatrix() * R;
  T.translation() = Eigen::Vector3d(0, 0, 1.3);
  hal::Intrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 140;
  K.cx = 79.5;
  K.cy = 59.5;
  ImageCaster caster;
  caster.prepare(s, T, K);
  EXPECT_LT(caster.mean_candidates_per_tile(), static_cast<double>(caster.primitive_count()));
  std::vector<float> depth;
  std::vector<std::uint32_t> slot;
  caster.cast_image(depth, slot);
  int agree = 0, total = 0, kind_agree = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d_opt((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      Hit ref;
      const bool any = intersect(s, Ray{T.translation(), T.linear() * d_opt}, ImageCaster::kNearM, kInf, ref);
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      ++total;
      ASSERT_TRUE(any);  // closed room
      agree += std::abs(depth[i] - ref.t) < 1e-4 * std::max(1.0, ref.t);
      kind_agree += caster.kind_of(slot[i]) == ref.kind;
      // the full hit reconstructed from the slot matches the reference where both agree
      if (caster.kind_of(slot[i]) == ref.kind && std::abs(depth[i] - ref.t) < 1e-4) {
        const Hit h = caster.hit(slot[i], static_cast<float>(u), static_cast<float>(v), depth[i]);
        EXPECT_LT((h.point - ref.point).norm(), 1e-3);
        EXPECT_GT(h.normal.dot(ref.normal), 0.99);
        const float c = caster.cos_incidence(slot[i], static_cast<float>(u), static_cast<float>(v), depth[i]);
        const Eigen::Vector3d dw = (T.linear() * d_opt).normalized();
        EXPECT_NEAR(c, -ref.normal.dot(dw), 3e-3);  // float
      }
    }
  // float vs double: allow a handful of grazing/edge pixels to differ
  EXPECT_GE(agree, total - total / 500);
  EXPECT_GE(kind_agree, total - total / 500);
  // single rays through the tile lists agree with the image pass
  for (int v = 3; v < K.height; v += 17)
    for (int u = 5; u < K.width; u += 13) {
      float t;
      const std::uint32_t sl = caster.cast(static_cast<float>(u), static_cast<float>(v), t);
      const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
      EXPECT_EQ(sl, slot[i]);
      EXPECT_NEAR(t, depth[i], 1e-5 * depth[i]);  // same ray, other float rounding
    }
}


TEST(PixelRays, OneRayModelForBothRenderers) {
  const hal::Intrinsics K = camera_intrinsics(176, 144, 43.6, 34.6);  // SR4000
  EXPECT_NEAR(K.fx, 220.1, 0.1);
  EXPECT_NEAR(K.fy, 231.2, 0.1);
  EXPECT_DOUBLE_EQ(K.cx, 87.5);
  const hal::Intrinsics C = camera_intrinsics(640, 480, 60.0);  // colour: square pixels
  EXPECT_DOUBLE_EQ(C.fx, C.fy);
  EXPECT_EQ(camera_intrinsics(0, -3, 60.0).width, 1);
  const PixelRays r(K);
  EXPECT_EQ(r.direction(K.cx, K.cy), Eigen::Vector3d(0, 0, 1));
  const Eigen::Matrix3d A = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Vector3d base, ex, ey;
  r.affine_map(A, base, ex, ey);
  for (double x : {-0.5, 0.0, 40.25, 175.5})
    for (double y : {-0.5, 10.0, 143.5}) {
      EXPECT_LT((base + x * ex + y * ey - A * r.direction(x, y)).norm(), 1e-12);
      EXPECT_NEAR(r.length(x, y), r.direction(x, y).norm(), 1e-12);
      EXPECT_NEAR(r.length_f(static_cast<float>(x), static_cast<float>(y)), r.length(x, y), 1e-6);
    }
}

// Random numbers for the randomised image-pass tests (an LCG: the same scenes on every run).
struct Lcg {
  std::uint64_t st;
  double operator()(double a, double b) {
    st = st * 6364136223846793005ull + 1442695040888963407ull;
    return a + (b - a) * static_cast<double>(st >> 11) * 0x1.0p-53;
  }
};

// A camera 1.2 m above the floor, turned by a random pan and tilt (optical frame).
Eigen::Isometry3d random_head_view(Lcg& rnd) {
  Eigen::Matrix3d body_R_optical;
  body_R_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(0, 0, 1.2));
  T.rotate(Eigen::AngleAxisd(rnd(-0.4, 0.4), Eigen::Vector3d::UnitZ()));
  T.rotate(Eigen::AngleAxisd(rnd(-0.3, 0.5), Eigen::Vector3d::UnitY()));
  T.rotate(body_R_optical);
  return T;
}

// The image pass skips, per row, the pixels that provably miss a primitive (spans).
// Against single rays through the tile lists (no spans) on random scenes with many
// slanted, grazing and partly visible primitives, no primitive may lose pixels.
TEST(ImageCaster, RowSpansLoseNoPixels) {
  Lcg rnd{12345};
  auto rot = [&]() {
    return Eigen::AngleAxisd(rnd(-3.2, 3.2), Eigen::Vector3d(rnd(-1, 1), rnd(-1, 1), rnd(-1, 1)).normalized());
  };
  hal::Intrinsics K = camera_intrinsics(200, 150, 70.0);
  int mismatch = 0, total = 0;
  for (int scene_no = 0; scene_no < 6; ++scene_no) {
    Scene s;
    s.has_floor = true;
    for (int i = 0; i < 12; ++i) {
      Box b;
      b.pose = Eigen::Isometry3d(Eigen::Translation3d(rnd(0.5, 6), rnd(-3, 3), rnd(0, 2.5))) * rot();
      b.half_extents_m = Eigen::Vector3d(rnd(0.01, 1.5), rnd(0.01, 1.5), rnd(0.01, 1.0));
      s.boxes.push_back(b);
      Cylinder c;
      c.a_m = Eigen::Vector3d(rnd(0.3, 6), rnd(-3, 3), rnd(0, 2.5));
      c.b_m = c.a_m + Eigen::Vector3d(rnd(-1, 1), rnd(-1, 1), rnd(-1, 1));
      c.radius_m = rnd(0.005, 0.3);
      c.capped_spheres = (i & 1) != 0;
      s.cylinders.push_back(c);
      Ellipsoid e;
      e.pose = Eigen::Isometry3d(Eigen::Translation3d(rnd(0.3, 6), rnd(-3, 3), rnd(0, 2.5))) * rot();
      e.radii_m = Eigen::Vector3d(rnd(0.02, 0.6), rnd(0.02, 0.6), rnd(0.02, 0.6));
      s.ellipsoids.push_back(e);
    }
    ImageCaster caster;
    caster.prepare(s, random_head_view(rnd), K);
    std::vector<float> depth;
    std::vector<std::uint32_t> slot;
    caster.cast_image(depth, slot);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        float t;
        const std::uint32_t sl = caster.cast(static_cast<float>(u), static_cast<float>(v), t);
        const std::size_t i = static_cast<std::size_t>(v) * K.width + u;
        ++total;
        // a pixel the single ray sees clearly nearer than the image pass: lost by a span
        if (ImageCaster::primitive_of(sl) != ImageCaster::primitive_of(slot[i]) && t < depth[i] - 1e-4f * t) ++mismatch;
      }
  }
  EXPECT_GT(total, 100000);
  EXPECT_LE(mismatch, total / 5000) << mismatch << " of " << total;  // float-rounding ties only
}


// The image pass tests ellipsoids and capsules 4 pixels at a time (SSE2) with the same
// float operations as its scalar loop: on random scenes of round primitives (many
// overlapping, grazing, camera inside some) every pixel's depth and slot equal the
// scalar pass's (set_simd(false)) bit for bit.
TEST(ImageCaster, SimdRoundPrimitivesBitIdenticalToScalar) {
  Lcg rnd{777};
  hal::Intrinsics K = camera_intrinsics(203, 151, 75.0);
  long differ = 0, hits = 0, total = 0;
  for (int scene_no = 0; scene_no < 5; ++scene_no) {
    Scene s;
    s.has_floor = scene_no % 2 == 0;
    for (int i = 0; i < 16; ++i) {
      Cylinder c;
      c.a_m = Eigen::Vector3d(rnd(0.05, 4), rnd(-2, 2), rnd(0.2, 2.2));
      c.b_m = c.a_m + Eigen::Vector3d(rnd(-0.8, 0.8), rnd(-0.8, 0.8), rnd(-0.8, 0.8));
      c.radius_m = rnd(0.01, 0.35);
      c.capped_spheres = i % 4 != 0;
      s.cylinders.push_back(c);
      Ellipsoid e;
      e.pose = Eigen::Isometry3d(Eigen::Translation3d(rnd(0.05, 4), rnd(-2, 2), rnd(0.2, 2.2))) *
               Eigen::AngleAxisd(rnd(-3.2, 3.2), Eigen::Vector3d(rnd(-1, 1), rnd(-1, 1), rnd(-1, 1)).normalized());
      e.radii_m = Eigen::Vector3d(rnd(0.02, 0.5), rnd(0.02, 0.5), rnd(0.02, 0.5));
      s.ellipsoids.push_back(e);
    }
    if (scene_no == 4) {  // camera inside a capsule and an ellipsoid
      Cylinder c;
      c.a_m = Eigen::Vector3d(-0.3, 0, 1.2);
      c.b_m = Eigen::Vector3d(0.3, 0.1, 1.3);
      c.radius_m = 0.2;
      c.capped_spheres = true;
      s.cylinders.push_back(c);
      Ellipsoid e;
      e.pose = Eigen::Isometry3d(Eigen::Translation3d(0.1, 0, 1.2));
      e.radii_m = Eigen::Vector3d(0.5, 0.4, 0.3);
      s.ellipsoids.push_back(e);
    }
    ImageCaster caster;
    caster.prepare(s, random_head_view(rnd), K);
    std::vector<float> depth;
    std::vector<std::uint32_t> slot;
    caster.cast_image(depth, slot);
    std::vector<float> depth_ref;
    std::vector<std::uint32_t> slot_ref;
    caster.set_simd(false);
    caster.cast_image(depth_ref, slot_ref);
    for (std::size_t i = 0; i < depth.size(); ++i) {
      ++total;
      if (slot_ref[i] < ImageCaster::kFloorSlot) ++hits;
      if (slot[i] != slot_ref[i] || std::memcmp(&depth[i], &depth_ref[i], sizeof(float)) != 0) ++differ;
    }
  }
  EXPECT_GT(hits, total / 4);  // the primitives cover much of the images
  EXPECT_EQ(differ, 0) << differ << " of " << total;
}

}  // namespace
}  // namespace att::sim
