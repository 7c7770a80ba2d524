#pragma once
// The GL projection built from K (DESIGN §5: "the GL projection must equal P = K [R | t]").
//
// The camera frame is OpenCV's (x right, y down, z forward), used directly as GL eye space; the
// clip matrix maps it so that the viewport's window coordinates are
//     x_win = u + 1/2,   y_win = v + 1/2,   with (u, v, 1) ∝ K p_C,
// i.e. pixel (i, j) — GL's window square [i, i+1] x [j, j+1], sampled at its centre
// (i + 1/2, j + 1/2) — is OpenCV's pixel whose centre is (u, v) = (i, j). GL's window rows then
// count DOWN the image, so glReadPixels' first row is the image's top row: the y flip is in the
// projection and no row is copied twice. Depth maps z_C ∈ [near, far] to NDC z ∈ [−1, 1].
//
//               | 2fx/W   0      2(cx+½)/W − 1    0           |
//     M_clip =  | 0       2fy/H  2(cy+½)/H − 1    0           |     (skew-free K)
//               | 0       0      (f+n)/(f−n)      −2fn/(f−n)  |
//               | 0       0      1                0           |
//
// Because y is flipped, front faces wind clockwise in window space; the renderer does not cull.
#include "trackgrasp/core/camera.hpp"
#include "trackgrasp/core/geometry.hpp"

namespace trackgrasp::render {

/// Clip coordinates from the camera frame C (OpenCV axes) for an image of cam.width x
/// cam.height. Throws core::Error("render", "near_m/far_m", ...) unless 0 < near < far.
core::Mat4 clip_from_camera(const core::PinholeCamera& cam, double near_m, double far_m);

/// clip_from_camera(cam) · X_CW: clip coordinates straight from the world.
core::Mat4 clip_from_world(const core::PinholeCamera& cam, double near_m, double far_m);

/// The pixel (u, v) that the matrix M (clip_from_world) and a W x H viewport put p_W at, by the
/// same arithmetic as GL (divide by w, viewport transform, minus the half pixel); for tests.
core::Vec2 pixel_from_clip(const core::Mat4& M, const core::Vec3& p_W, int width, int height);

}  // namespace trackgrasp::render
