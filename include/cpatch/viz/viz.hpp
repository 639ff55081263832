#pragma once
/// \file
/// The pictures of a frame's result, all of it (namespace cpatch::viz).
///
/// \code
///   #include "cpatch/viz/viz.hpp"                       // link cpatch::viz (libpng)
///   viz::DepthImageOptions grey;
///   grey.colour_map = viz::ColourMap::kGrey;            // quiet background for status colours
///   viz::ImageResult bg = viz::depth_image(view, grey); // or colour_image(cloud)
///   viz::OverlayScene scene;                            // circles, (patch, status, label), grasp pose
///   scene.patches.push_back({patch, patch_status(candidate.reason), seed});
///   std::string why;
///   if (!viz::draw_overlay(bg.image, intrinsics, scene, {}, &why) ||
///       !viz::write_png(bg.image, "frame.png", &why)) report(why);
///   viz::PlyScene ply;                                  // the same in 3D for MeshLab / CloudCompare
///   viz::append_cloud(ply, cloud);
///   viz::append_patch(ply, patch, PatchStatus::kSelected);
///   viz::write_ply(ply, "frame.ply", &why);
/// \endcode
///
/// Headers, one idea each:
/// - image.hpp: Rgb8 and Image, the canvas;
/// - cloud_images.hpp: depth_image(), colour_image() of an organized cloud;
/// - raster.hpp: antialiased lines, polylines and discs, filled polygons (pixels);
/// - draw.hpp: sensor-frame segments, circles, patches and frames through the intrinsics, clipped behind the camera;
/// - text.hpp: a built-in 5x7 font, labels and legends;
/// - status_colours.hpp: the colours of the six patch statuses (cpatch/refine/patch_status.hpp);
/// - overlay.hpp: draw_overlay(), the whole picture;
/// - png.hpp, ply.hpp: the writers (compiled, in cpatch::viz).
///
/// The library never prints; drawing never throws (Image's constructor does on a bad size).
/// Thread safety: functions are reentrant; draw on distinct images concurrently.

#include "cpatch/refine/patch_status.hpp"
#include "cpatch/viz/cloud_images.hpp"
#include "cpatch/viz/draw.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/viz/overlay.hpp"
#include "cpatch/viz/ply.hpp"
#include "cpatch/viz/png.hpp"
#include "cpatch/viz/raster.hpp"
#include "cpatch/viz/status_colours.hpp"
#include "cpatch/viz/text.hpp"
