#pragma once
// Mean-shift colour segmentation of the background (paper Section V.A) and the region description
// that surface selection ranks.
//  - segment_baseline: the paper's method, OpenCV's pyrMeanShiftFiltering on the full frame plus
//    region labelling. About half a second per 640x480 frame on two cores: too slow to overlay
//    live.
//  - segment_fast: ours. Mean shift in CIE Lab (perceptually uniform, so one colour radius means
//  the
//    same everywhere) on a reduced image, in parallel stripes (cv::parallel_for_), labelled and
//    small regions merged at that scale, then labels brought back to full resolution with the
//    boundary pixels reassigned to the nearest region colour, so outlines stay at full resolution.
// Both return the same Segmentation, whose regions carry what surface selection needs.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace ldv::vision {

struct Region {
  int id = 0;  // value in Segmentation::labels
  int area_px = 0;
  cv::Rect bbox;
  Eigen::Vector2d centroid_px{0.0, 0.0};
  cv::Vec3d mean_bgr{0, 0, 0};  // 0..255
  cv::Vec3d mean_lab{0, 0, 0};  // L 0..100, a and b about -128..127
  // What the 633 nm beam sees: the mean red channel, 0..1. Red, white and pink are high.
  double red_reflectance = 0.0;
  double redness = 0.0;     // (R - max(G, B)) / 255, clipped at 0
  double whiteness = 0.0;   // bright and unsaturated, 0..1
  double smoothness = 0.0;  // 1 / (1 + mean interior gradient / 4 grey levels per px); 1 = flat
  std::vector<cv::Point> outline;  // simplified outer contour (only for regions >= outline_min_px)
};

struct Segmentation {
  cv::Mat labels;  // CV_32S, one region id per pixel, ids 0..regions.size()-1
  std::vector<Region> regions;
};

struct BaselineSegmentParams {
  double spatial_radius_px = 10.0;  // pyrMeanShiftFiltering sp
  double colour_radius = 20.0;      // pyrMeanShiftFiltering sr (BGR units)
  int max_level = 1;                // pyramid levels of pyrMeanShiftFiltering
  int label_tolerance = 2;          // neighbours with every channel within this are one region
  int min_region_px = 64;           // smaller regions merge into their most similar neighbour
  int outline_min_px = 400;
};

struct FastSegmentParams {
  int downscale = 4;              // mean shift runs on the image reduced by this factor
  int spatial_radius_px = 3;      // at the reduced scale
  double colour_radius = 6.0;     // Lab units
  int iterations = 6;             // mean-shift iterations per pixel (stops earlier on convergence)
  double label_distance = 1.5;    // Lab distance joining neighbours after filtering
  int min_region_px = 64;         // at full resolution
  bool refine_boundaries = true;  // reassign full-resolution boundary pixels by colour
  int threads = 2;                // parallel stripes (the machine has two cores)
  int outline_min_px = 400;
};

Segmentation segment_baseline(const cv::Mat& bgr, const BaselineSegmentParams& params = {});
// Where segment_fast spends its time (wall-clock milliseconds), for the benchmark.
struct SegmentTimings {
  double reduce_ms = 0.0;      // resize + Lab
  double mean_shift_ms = 0.0;  // the filter
  double label_ms = 0.0;       // labelling + small-region merge
  double refine_ms = 0.0;      // upsampling + boundary refinement
  double describe_ms = 0.0;    // region statistics and outlines
};

Segmentation segment_fast(const cv::Mat& bgr, const FastSegmentParams& params = {},
                          SegmentTimings* timings = nullptr);

// Region statistics for a label image (ids 0..n-1, as produced by relabel_compact).
std::vector<Region> describe_regions(const cv::Mat& bgr, const cv::Mat& labels, int outline_min_px);

// Renumbers a CV_32S label image to 0..n-1 in raster order of first appearance; returns n.
int relabel_compact(cv::Mat& labels);

// Agreement of a segmentation with a reference label map (e.g. the simulator's surface ids).
// Adjusted Rand index (1 = identical partitions, about 0 = chance); pixels whose reference label
// is `ignore_label` are skipped. `stride` subsamples the pixels.
double adjusted_rand_index(const cv::Mat& labels, const cv::Mat& reference, int stride = 1,
                           int ignore_label = -1);
// Fraction of reference boundary pixels within tolerance_px of a boundary of `labels`.
double boundary_recall(const cv::Mat& labels, const cv::Mat& reference, int tolerance_px = 2);

}  // namespace ldv::vision
