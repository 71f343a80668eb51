#pragma once
// A person's own neutral 3D shape from the head turning in a video (docs/method.md,
// departure 24; method limitation 1): a frontal 2D track does not show how deep a face is,
// so masks take the standard mask K0's depth; when the head turns, the same points seen from
// several directions do. Rigid structure from motion under a scaled orthographic camera, on
// frames where the face holds still in expression (the caller picks them: neutral frames).
#include <string>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona {

struct ShapeFromMotionOptions {
  int iterations = 30;
  // How far (mm, one standard deviation) a point's depth is expected to lie from the prior's:
  // the weight of the prior against the frames. With little rotation the prior wins smoothly.
  double priorSd = 3.0;
  // The frames' view directions must spread by at least this much (RMS angle about their
  // mean, degrees); below it the depth is not observable and the prior is returned.
  double minSpreadDegrees = 4.0;
  // Before any fit, the views are measured against the prior's shape; below this fraction of
  // minSpreadDegrees there the prior is returned without fitting (a frontal video costs one
  // camera per frame instead of the whole fit).
  double quickRejectFraction = 0.5;
  int minFrames = 10;  // per half of the cross-validation: 20 frames in all
  // Frames whose reprojection RMS exceeds this multiple of the median frame's are left out
  // (an expression the caller took for neutral, a tracker slip); within the frames kept, a
  // point farther from the shape than this multiple of that point's median distance (the
  // median taken as at least 0.25 px) is left out of its position and of the frame's camera
  // (a smaller action the caller missed: a few points moved by a few pixels).
  double outlierFactor = 3.0;
  // The cross-validation's halves alternate blocks of this many consecutive frames.
  int crossValidationBlock = 12;
};

struct MotionShape {
  // The 68 iBUG points in 3D in the mask frame: the recovered shape moved onto the prior by
  // the similarity on the stable points (MaskTopology::kStablePoints), as preprocessing
  // registers a scan's mask to K0. The prior itself when not recovered.
  Points3 points;
  bool recovered = false;  // false: too few frames or too little rotation (reason says)
  int framesGiven = 0;     // frames passed in with 68 finite points
  int framesUsed = 0;      // after leaving out the outliers
  // RMS angle of the used frames' view directions about their mean (measured against the prior
  // when the quick look rejected the frames: framesUsed is then 0)
  double spreadDegrees = 0;
  double rms = 0;          // reprojection RMS over the used frames, pixels
  double depthChange = 0;  // mean |z − prior z| over the 68 points, mm
  // Two-fold cross-validation (when the head turns enough): the reprojection RMS (pixels) of
  // a shape fitted to every other used frame on the frames it was not fitted to, and of the
  // same shape with the prior's depth. Recovered only when the first is the smaller: the
  // depth predicts unseen views better than the prior's.
  double heldOutRms = 0, heldOutPriorDepthRms = 0;
  std::string reason;  // one line: why not recovered ("" when recovered)
};

// 'imagePoints': per frame the 68 iBUG points in image pixels (y down), each finite; frames
// with fewer points are ignored. 'prior': 68 points in 3D in the mask frame (K0's iBUG
// vertices, or a better guess), the starting shape and the prior of the depths.
// InvalidArgument for a prior that is not 68 finite points.
MotionShape shapeFromMotion(const std::vector<Points2>& imagePoints, const Points3& prior,
                            const ShapeFromMotionOptions& options = {});

}  // namespace persona
