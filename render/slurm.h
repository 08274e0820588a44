// `solidray slurm`: a picture or an animation split into pieces (a tile of a frame each), one
// Slurm job-array task per piece and a merge job that depends on the array.
#pragma once

#include "lang/parser.h"
#include "render/animation.h"
#include "render/renderer.h"

#include <string>
#include <vector>

namespace solidray {

// What to split and how to run it.
struct SlurmRequest {
  std::string self;                      // absolute path of this solidray binary (the tasks run it)
  std::string scene;                     // absolute path of the scene
  std::vector<std::string> render_args;  // render options every task gets (checked already)
  FramePlan plan;                        // the frames
  ParseOptions parse;                    // for the fingerprints --resume checks
  RenderOptions render;                  // size and the options that change pixels
  int tiles = 1;
  int cpus_per_task = 1;   // each task renders with this many threads
  std::string partition;   // --partition, empty: the cluster's default
  std::string time_limit;  // --time, empty: the partition's default
  std::string out_dir;     // absolute; assumed shared by every node
  bool submit = false;     // run sbatch (else print the commands)
  bool wait = false;       // follow the jobs until they end
  bool resume = false;     // only the pieces and frames that are not done
};

// Writes OUT/slurm/render.sbatch, merge.sbatch and submit.sh, and submits (and follows) them when
// asked. Returns kExitOk, kExitSceneError (the scene does not parse), kExitIoError, or
// kExitJobsFailed (a task or the merge did not complete).
int run_slurm(const SlurmRequest& request);

// The file of piece `tile` of `frame` below out_dir (frame ignored when not animated).
std::string piece_path(const SlurmRequest& request, int frame, int tile);
// The merged file of `frame` below out_dir.
std::string frame_path(const SlurmRequest& request, int frame);

}  // namespace solidray
