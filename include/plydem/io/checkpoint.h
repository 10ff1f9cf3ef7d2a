#pragma once
/**
 * @file
 * Checkpoints: the whole State and the changed Topology of a run in one HDF5 file
 * (readable with h5dump or h5py), with the scene's entries, so that `plydem --restart`
 * rebuilds the same model and continues bit for bit. The file is written under a
 * temporary name and renamed, so the previous checkpoint stays until the new one is
 * complete; its first 512 bytes (an HDF5 user block) hold a magic string, the file's
 * size and a 64-bit FNV-1a checksum of the rest, which a restart verifies before
 * handing the file to HDF5.
 */
#include <plydem/solver/model.h>
#include <plydem/solver/state.h>

#include <string>
#include <utility>
#include <vector>

namespace plydem
{
/// What a checkpoint holds.
struct Checkpoint
{
  std::string scene_file;
  /// The scene's entries as they were when the run started.
  std::vector<std::pair<std::string, std::string>> entries;
  Topology topology;
  State state;
};

/// Writes @p state and @p model's topology to @p path (atomically). Throws OutputError.
void
write_checkpoint(const std::string &path, const Model &model, const State &state);

/// Reads the checkpoint at @p path. Throws InputError when it is missing, truncated,
/// corrupted or of another format.
Checkpoint
read_checkpoint(const std::string &path);

/**
 * Throws InputError naming the first entry of @p scene that differs from the
 * checkpoint's in a way that changes the model (mesh, materials, interfaces, loads,
 * boundary conditions, time step); the end time, threads and output entries may change.
 */
void
check_scene_unchanged(const Scene &scene, const Checkpoint &checkpoint);

/// Throws InputError when @p state does not fit @p model (sizes of every field).
void
check_state_fits(const Model &model, const State &state, const std::string &path);
} // namespace plydem
