// plydem command line: run a scene, check it, or print the parameters.
#include <plydem/driver/run.h>
#include <plydem/scene/parameters.h>
#include <plydem/solver/distribution.h>

#include <deal.II/base/mpi.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace
{
void
usage(std::ostream &out)
{
  out << "usage: plydem [--threads N] [--quiet] SCENE.prm   run a scene\n"
         "       plydem --check SCENE.prm                   validate it and report the model "
         "size,\n"
         "                                                  stable time step and memory, without "
         "running\n"
         "       plydem --include-dir DIR ...               the scene may also INCLUDE files "
         "below DIR\n"
         "       plydem --restart DIR [SCENE.prm]           continue the run whose output "
         "directory\n"
         "                                                  DIR holds a checkpoint (the scene "
         "may change\n"
         "                                                  only its end time, threads and "
         "output)\n"
         "       plydem --print-parameters                  every parameter with its default, "
         "allowed\n"
         "                                                  values, unit and documentation "
         "(Markdown)\n"
         "       plydem --help\n"
         "       mpirun -np N plydem [OPTIONS] SCENE.prm    run on N MPI ranks (threads per rank)\n"
         "exit codes: 0 success, 2 bad input, 3 numerical failure (the last good state is "
         "written),\n"
         "            4 an output file could not be written, 130/143 interrupted by "
         "SIGINT/SIGTERM\n"
         "            (a checkpoint is written)\n";
}
} // namespace

int
main(int argc, char **argv)
{
  using namespace plydem;
  // Beyond the file size limit (ulimit -f) a write fails with EFBIG, reported as an
  // output failure naming the file, instead of the process dying without a word.
  std::signal(SIGXFSZ, SIG_IGN);
  // Under mpirun every rank runs the scene, each its part; rank 0 alone prints (the
  // others' messages are the same). A process started without a launcher never
  // initialises MPI.
  std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  // Takes the output of ranks other than 0 and keeps none of it.
  struct Discard : std::streambuf
  {
    int
    overflow(const int c) override
    {
      return c;
    }
  } silenced;
  // Gives the streams their buffers back before `silenced` goes (libraries flush
  // std::cout when they unload).
  struct Restore
  {
    std::streambuf *out = std::cout.rdbuf(), *err = std::cerr.rdbuf();
    ~Restore()
    {
      std::cout.rdbuf(out);
      std::cerr.rdbuf(err);
    }
  } restore;
  // Tasks of one srun step (not the batch script itself, which Slurm also describes).
  const char *step_tasks = std::getenv("SLURM_STEP_NUM_TASKS");
  const int slurm_tasks = step_tasks != nullptr ? std::atoi(step_tasks) : 0;
  if (!launched_by_mpi() && slurm_tasks > 1)
  {
    std::cerr << "plydem: srun started " << slurm_tasks
              << " tasks without MPI (each would run the whole scene into the same files); "
                 "allowed: srun with its MPI plugin (srun --mpi=pmix) or mpirun\n";
    return exit_bad_input;
  }
  mpi = initialise_mpi(argc, argv);
  if (mpi)
  {
    // srun without MPI support starts its tasks as separate one-rank runs, which would
    // all write the same files.
    if (slurm_tasks > 1 && dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1)
    {
      std::cerr << "plydem: Slurm started " << slurm_tasks
                << " tasks that MPI sees as separate one-rank runs; allowed: srun with its MPI "
                   "plugin (srun --mpi=pmix) or mpirun\n";
      return exit_bad_input;
    }
    if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
    {
      std::cout.rdbuf(&silenced);
      std::cerr.rdbuf(&silenced);
    }
  }
  bool check = false;
  RunOptions options;
  std::string scene_file;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h")
    {
      usage(std::cout);
      return exit_success;
    }
    if (a == "--print-parameters")
    {
      print_parameters(std::cout);
      return exit_success;
    }
    if (a == "--check")
      check = true;
    else if (a == "--quiet")
      options.quiet = true;
    else if ((a == "--restart" || a == "--threads" || a == "--include-dir") && i + 1 == argc)
    {
      std::cerr << "plydem: option '" << a << "' needs a value; allowed: "
                << (a == "--restart"   ? "--restart DIR, the output directory of a run with a "
                                         "checkpoint"
                    : a == "--threads" ? "--threads N, an integer 0..256 (0: all cores)"
                                       : "--include-dir DIR, a directory")
                << "\n";
      usage(std::cerr);
      return exit_bad_input;
    }
    else if (a == "--restart")
      options.restart_directory = argv[++i];
    else if (a == "--include-dir")
      options.include_dirs.push_back(argv[++i]);
    else if (a == "--threads")
    {
      const std::string n = argv[++i];
      if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos ||
          std::stoul(n) > 256)
      {
        std::cerr << "plydem: --threads '" << n << "': allowed: an integer 0..256 (0: all cores)\n";
        return exit_bad_input;
      }
      options.threads = std::stoul(n);
    }
    else if (!a.empty() && a[0] == '-')
    {
      std::cerr << "plydem: unknown option '" << a << "'\n";
      usage(std::cerr);
      return exit_bad_input;
    }
    else if (scene_file.empty())
      scene_file = a;
    else
    {
      std::cerr << "plydem: more than one scene file given ('" << scene_file << "', '" << a
                << "')\n";
      return exit_bad_input;
    }
  }
  if (scene_file.empty() && options.restart_directory.empty())
  {
    usage(std::cerr);
    return exit_bad_input;
  }
  return execute_scene(scene_file, check, options);
}
