// Under ThreadSanitizer OpenCV runs its parallel loops on the calling thread: its TBB workers are
// not instrumented, so handing a loop's data to them and joining them is invisible to TSan, and
// every parallel loop of the vision code was reported as a race (scripts/test-sanitizers tsan).
// Our own threads (the engine, the clocks, the device guard) are what that run is for.
#if defined(__SANITIZE_THREAD__)
#include <opencv2/core/utility.hpp>

namespace {
const bool kOpenCvSerial = (cv::setNumThreads(0), true);
}  // namespace
#endif
