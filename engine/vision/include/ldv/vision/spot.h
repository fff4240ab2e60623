#pragma once
// Laser spot detection (paper Section V.C, Fig. 7, Table 3).
//
// Two detectors with the same output: a spot centre with an uncertainty, or an honest "no spot".
//  - detect_spot_paper: the paper's detector. Seed -> flood fill -> first centroid -> nearby red
//    speckle blobs thresholded from a histogram of red-like pixels -> closing -> second centroid;
//    accepted when both centroids agree within ~1 px (their mean is returned), else reseeded.
//  - detect_spot_difference: ours. The LDV can switch its laser off, so the laser-on frame minus a
//    laser-off frame (or a running background) leaves the spot alone; speckle blobs are merged and
//    the centre is the fixed point of a Gaussian-windowed intensity centroid, whose noise is
//    propagated into the uncertainty. A peak below a noise-relative threshold is "no spot".
// Both accept a search region: a seed with a radius (operator click) or the epipolar segment of
// the laser ray (ldv::geom::epipolar_segment), so only pixels that the beam can reach are examined.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ldv::vision {

struct SpotDetection {
  Eigen::Vector2d pixel{0.0, 0.0};  // sub-pixel centre; (0,0) is the centre of the top-left pixel
  double uncertainty_px = 0.0;      // 1-sigma radial estimate of the centre error
  double score = 0.0;  // detector-specific strength: peak SNR (ours), mean redness (paper)
  int area_px = 0;     // pixels of the merged spot region
  int attempts = 1;    // paper detector: seeds tried until the centroids agreed
};

// Where to look. Empty = the whole image.
struct SpotSearchRegion {
  std::optional<Eigen::Vector2d> seed;    // operator click or predicted spot
  double seed_radius_px = 12.0;           // search disc around the seed
  std::vector<Eigen::Vector2d> epipolar;  // projected laser ray, near to far (polyline)
  double epipolar_half_width_px = 4.0;    // band around the polyline (calibration error)

  bool empty() const { return !seed && epipolar.empty(); }
  // CV_8U mask (255 = searchable) of the given size. Whole image when empty.
  cv::Mat mask(cv::Size size) const;
};

// Redness of a BGR image as CV_32F: R - max(G, B), the colour cue of a HeNe (633 nm) spot.
cv::Mat redness_image(const cv::Mat& bgr);

struct PaperSpotParams {
  double min_seed_redness = 40.0;    // a seed must land on (or snap to) a pixel this much
                                     // redder than the surface around it
  int background_half_px = 40;       // window for the surface's own (median) redness
  double flood_tolerance = 30.0;     // flood fill: floating range on the redness image
  double neighbourhood_scale = 3.0;  // speckle search window = scale x flood-fill radius
  int min_neighbourhood_px = 8;      // ... and at least this half-width
  int close_kernel_px = 3;           // dilation-then-erosion (closing) kernel size
  double agree_px = 1.0;             // both centroids must agree within this
  int max_attempts = 4;              // reseeds (seed <- second centroid) before giving up
  int max_region_px = 20000;         // a flood fill larger than this is not a spot
};

// The paper's detector. Without a seed in `region`, the seed is the reddest pixel of the region
// (for the epipolar segment: the reddest pixel of the band), as in the paper's automatic mode.
std::optional<SpotDetection> detect_spot_paper(const cv::Mat& frame_bgr,
                                               const SpotSearchRegion& region,
                                               const PaperSpotParams& params = {});

struct DifferenceSpotParams {
  double detect_sigma = 7.0;     // peak of the smoothed difference must exceed this x noise
  double min_peak = 6.0;         // ... and this many grey levels (smoothed)
  double smooth_sigma_px = 1.2;  // pre-smoothing for the peak search only
  double merge_fraction = 0.15;  // speckle blobs above this fraction of the peak are merged
  double merge_radius_px = 6.0;  // ... when within this distance of the main blob
  double min_red_fraction =
      0.5;                 // laser-like (red-gain) share of the signal (rejects grey changes)
  int max_area_px = 6000;  // a larger changed region is a scene change, not a spot
  double max_negative_fraction = 0.2;  // darkening around the region (motion) vs its signal
  int max_candidates = 4;              // peaks tried, brightest first, until one passes the tests
  double max_off_change_fraction = 0.25;  // three frames: change between the two laser-off frames
                                          // around the region (motion) vs its signal
  int centroid_iterations = 30;           // windowed-centroid fixed-point iterations
  double window_scale = 1.5;              // Gaussian window sigma = scale x measured spot sigma
};

// Laser-on frame minus laser-off frame (same camera pose, ideally consecutive frames).
std::optional<SpotDetection> detect_spot_difference(const cv::Mat& laser_on_bgr,
                                                    const cv::Mat& laser_off_bgr,
                                                    const SpotSearchRegion& region,
                                                    const DifferenceSpotParams& params = {});

// Three frames: laser off, laser on, laser off again (consecutive, same camera pose). The laser is
// only in the middle frame, while anything that moves (a person in a red shirt walking through the
// band) changes between the two laser-off frames too: a candidate under such a change is rejected.
// The laser-on frame is differenced against the mean of the two laser-off frames. Costs one frame
// period more than the two-frame detector.
std::optional<SpotDetection> detect_spot_difference3(const cv::Mat& laser_off_before_bgr,
                                                     const cv::Mat& laser_on_bgr,
                                                     const cv::Mat& laser_off_after_bgr,
                                                     const SpotSearchRegion& region,
                                                     const DifferenceSpotParams& params = {});

// Running laser-off background for when the laser cannot be switched off every frame: an
// exponential average of frames known to have no laser (or, with a slow rate, of all frames).
class SpotBackground {
 public:
  explicit SpotBackground(double rate = 0.1) : rate_(rate) {}
  void update(const cv::Mat& frame_bgr);  // resets itself when the frame size changes
  bool ready() const { return !mean_.empty(); }
  cv::Mat background_bgr() const;  // CV_8UC3
  void reset() { mean_.release(); }

 private:
  double rate_;
  cv::Mat mean_;  // CV_32FC3
};

}  // namespace ldv::vision
