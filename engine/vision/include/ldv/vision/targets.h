#pragma once
// Moving-target detection in the PTZ feed while the camera is still (paper Section V.A: "once a
// human target is found"): background subtraction (selective running mean, or OpenCV MOG2), blob
// filtering, an optional HOG people detector to confirm person blobs, and tracks with stable ids
// (greedy IoU association with a constant-velocity prediction).
//
// A small class with an explicit update(): feed every frame in order; no threads. Call reset()
// whenever the camera moves (the background model is only valid for a still camera).
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace cv {
class BackgroundSubtractorMOG2;
class HOGDescriptor;
}  // namespace cv

namespace ldv::vision {

enum class TargetKind { person, vehicle, other };

struct Track {
  int id = 0;    // stable across frames; never reused
  cv::Rect box;  // latest (smoothed) box
  cv::Point2d velocity_px_per_frame{0.0, 0.0};
  TargetKind kind = TargetKind::other;
  int hits = 0;            // frames with a matched detection
  int missed_frames = 0;   // consecutive frames without one
  bool confirmed = false;  // hit often enough to be reported
  bool hog_confirmed = false;
  cv::Point2d birth_centre{0.0, 0.0};
  double max_displacement_px = 0.0;  // farthest the centre has been from where it was born
  bool appearance = false;  // born from the appearance (people detector) cue, not from motion
  // Where an appearance-born person stood while the background model learnt them (empty: none).
  // When they walk off, their ghost shows up here as foreground, joined to their own blob.
  cv::Rect stand_box;
};

// Background model. selective (default): a running mean that is NOT updated inside confirmed
// tracks, so a person who stops keeps being detected, while everything else - including the
// ghost a person leaves where they stood at start-up - is learnt at the normal rate. mog2:
// OpenCV's mixture of Gaussians with shadow suppression (learns a person standing for about
// a second into the background).
enum class BackgroundKind { selective, mog2 };

struct TargetParams {
  BackgroundKind background = BackgroundKind::selective;
  double bg_rate = 0.02;           // selective: per-frame update rate outside confirmed tracks
  double bg_rate_tracked = 5e-4;   // ... and inside them (so a stale track fades eventually)
  double fg_sigma = 5.0;           // selective: foreground above this x the robust noise sigma
  double fg_min_dn = 10.0;         // ... and at least this many grey levels (largest channel)
  double ghost_edge_ratio = 1.2;   // selective: a blob whose outline is this much sharper in the
                                   // background model than in the frame is a ghost
  int history = 300;               // mog2 history (frames)
  double var_threshold = 25.0;     // mog2 squared Mahalanobis threshold
  double learning_rate = -1.0;     // mog2 rate; -1 = automatic from history
  int warmup_frames = 5;           // frames learnt before anything is reported
  int min_area_px = 150;           // foreground blobs smaller than this are noise (or the laser)
  int merge_gap_px = 6;            // blobs this close are one target (split by similar colours)
  double person_min_aspect = 1.3;  // height / width at or above this is a person
  double match_iou = 0.15;         // association threshold against the predicted box
  int confirm_hits = 2;            // hits before a track is reported
  double confirm_motion_px = 3.0;  // ... and moved this far since birth (ghosts never move)
  int max_missed = 8;              // frames a track survives without detections
  double box_smoothing = 0.5;      // weight of the new detection in the box update
  bool use_hog = false;            // run cv::HOGDescriptor's people detector on person blobs
  // Selective model: foreground pixels outside confirmed tracks learn at this slower rate, so a
  // person is not partly learnt into the background before their track is confirmed (the
  // learnt tint stayed behind as a faint ghost inside the track and shifted its box).
  double bg_rate_foreground = 0.005;
  // Appearance cue for people who have not moved yet (a motion detector cannot see someone who
  // stood still since the background was learnt): OpenCV's Daimler HOG people detector (48x96
  // window) over the whole frame, upscaled so that people of ~65 px fill the window, every
  // appearance_every-th frame while no moving track is confirmed. Its boxes become tracks that
  // are confirmed by repeated detections instead of by motion.
  bool use_appearance = true;
  double appearance_upscale = 1.5;
  double appearance_threshold = 1.2;  // SVM margin of a people-detector window
  int appearance_every = 3;
  // Ghost of a person who stood still while the background learnt them: the background model
  // inside their stand box holds their picture. Once they move, that picture is found again in
  // the frame (template match, within this many pixels of the stand box); a foreground pixel of
  // the stand box where the frame does not show the shifted person but the background does is
  // the ghost, and the background there is re-initialised from the frame.
  // Off by default: it removes the walk-off ghost at 3.2-4.7 s (seed 3: no errors there), but
  // over the whole walk it measured precision/recall 0.83/0.83 on seed 3 (0.92/0.92 without):
  // people who later stand inside an old stand box lose pixels. Not finished.
  bool clear_vacated = false;
  int vacated_search_px = 24;
  int stand_margin_px = 3;  // the stand box is the appearance box grown by this much
  // Foreground pixels outside every track box (grown by 4 px) learn at bg_rate, not at
  // bg_rate_foreground: what is left of a ghost must not linger in the model for many seconds
  // (a person who comes back to where they stood was then invisible to motion).
  // Off by default: on seeds 3 and 5 it let standing people be learnt into the background
  // (parts of them outside their box learnt fast), precision fell to 0.87-0.91.
  bool slow_fg_only_near_tracks = false;
  // A track that misses its detection keeps this fraction of its velocity per frame (a person
  // who stops, or whose blob is lost for a frame, does not keep drifting).
  // 1 (off) by default: 0.5 was measured only together with slow_fg_only_near_tracks, which
  // made things worse, and there was no time to measure it alone.
  double coast_velocity_decay = 1.0;
  // Extent of a moving person from the frame difference, not from the background model. The
  // background can hold the person's own picture (they stood there while it was learnt, or
  // nearly there): then the foreground is their ghost plus a sliver at their leading edge, and
  // its box is both too wide (the ghost) and badly placed. The difference of this frame against
  // the one motion_lag_frames back marks only what moved: the person's outline now and then
  // (static ghosts and walls never show). For a confirmed track with at least
  // motion_min_px_per_row x its box height such pixels near its predicted box, their bounding
  // box is the track's measurement; drop_ghosts leaves the pixels inside it alone (else it
  // learnt the leading edge of a person who walks off their own picture into the background,
  // and the picture was dragged along with them to where they stopped next).
  bool use_motion_extent = true;
  int motion_lag_frames = 2;
  double motion_min_px_per_row = 0.5;
  double motion_min_height_ratio = 0.7;  // ... and spanning at least this x its box height
  int motion_margin_px = 6;  // the search region is the predicted box grown by this (+ 2 |v|)
};

class TargetDetector {
 public:
  explicit TargetDetector(const TargetParams& params = {});
  ~TargetDetector();
  TargetDetector(const TargetDetector&) = delete;
  TargetDetector& operator=(const TargetDetector&) = delete;

  // Processes the next frame; returns the confirmed tracks (live ones, possibly coasting).
  std::vector<Track> update(const cv::Mat& frame_bgr);
  void reset();

  const std::vector<cv::Rect>& detections() const { return detections_; }  // this frame's blobs
  const cv::Mat& foreground() const { return foreground_; }                // CV_8U, 255 = moving
  const std::vector<Track>& all_tracks() const { return tracks_; }
  const cv::Mat& background() const { return background_; }  // selective model, CV_32FC3

 private:
  TargetParams params_;
  cv::Mat selective_foreground(const cv::Mat& frame_bgr);
  void drop_ghosts(const cv::Mat& frame_bgr, const cv::Mat& fg);  // fg: CV_8U mask tested
  void clear_vacated(const cv::Mat& frame_bgr);
  // Per track (same order as tracks_): bounding box of the moving pixels near its predicted
  // box, or an empty rect (not confirmed, not moving, or no earlier frame yet).
  std::vector<cv::Rect> motion_boxes(const cv::Mat& frame_bgr,
                                     const std::vector<cv::Rect>& predicted);
  std::vector<cv::Mat> recent_;  // the last motion_lag_frames frames, oldest first
  double fg_threshold_ = 0.0;    // this frame's foreground threshold (grey levels)

  cv::Ptr<cv::BackgroundSubtractorMOG2> mog_;
  cv::Mat background_;  // selective model, CV_32FC3
  std::unique_ptr<cv::HOGDescriptor> hog_;
  std::unique_ptr<cv::HOGDescriptor> people_;  // appearance cue (Daimler)
  std::vector<cv::Rect> appearance_people(const cv::Mat& frame_bgr) const;
  std::vector<Track> tracks_;
  std::vector<cv::Rect> detections_;
  cv::Mat foreground_;
  int frames_ = 0;
  int next_id_ = 1;
};

// Foreground blobs of a binary mask as boxes: morphological clean-up, components, merge of boxes
// closer than merge_gap_px, area filter. Exposed for tests.
std::vector<cv::Rect> foreground_blobs(const cv::Mat& foreground, int min_area_px,
                                       int merge_gap_px);

double box_iou(const cv::Rect& a, const cv::Rect& b);

}  // namespace ldv::vision
