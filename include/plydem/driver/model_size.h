#pragma once
/**
 * @file
 * The size of the model a scene asks for, from the scene alone: cells, nodes,
 * interface points and the memory of a run, so that a model that cannot fit is
 * refused before anything of it is allocated.
 */
#include <plydem/scene/scene.h>

#include <cstddef>
#include <string>

namespace plydem
{
/// Counts of the model a scene builds (as doubles: a scene may ask for more than an
/// index can hold).
struct ModelSize
{
  double cells = 0, nodes = 0, interface_points = 0, debonding_points = 0;
  double plastic_points = 0;     ///< quadrature points of plastic plies
  double largest_ply_values = 0; ///< cells x nodes per cell of the largest ply (output)
  /// Bytes of a run: the model, the solver's vectors and the output of one frame.
  double bytes = 0;
};

/**
 * The model size of @p scene run with @p threads threads. The bytes come from peak
 * resident sets measured with /usr/bin/time on 10 000 to 360 000 cells (hexahedra
 * and wedges, degree 1 and 2, tied, debonding, plastic); they fit within 10 %:
 * 160 MiB for the program, 0.72 kB per cell, 0.41 kB per node, 0.22 kB per interface
 * point (0.5 kB more if it debonds), 90 B per plastic quadrature point, 24 B per node
 * and thread, and 0.27 kB per cell and cell node of the largest ply for its output.
 * A [0/90]s plate of degree-1 hexahedra takes about 2.25 kB per cell in all.
 */
ModelSize
estimate_model_size(const Scene &scene, unsigned int threads);

/// MemAvailable of /proc/meminfo in bytes; 0 if it cannot be read.
double
available_memory();

/// The memory a run may still take, the least of what the machine has available, the
/// process's address-space limit (ulimit -v) and its control group's limit (a batch
/// system's), and which of them it is.
struct MemoryLimit
{
  double bytes = 0; ///< infinite: none known
  std::string source;
};

MemoryLimit
memory_limit();

/// Refuses (InputError) a model that cannot fit: more nodes or cells than an index
/// holds, or a run that needs more than the available memory (@p processes on this
/// machine each holding the whole model: MPI ranks). Returns the estimate of one.
ModelSize
check_model_size(const Scene &scene, unsigned int threads, unsigned int processes = 1);
} // namespace plydem
