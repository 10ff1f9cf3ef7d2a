// Checks or runs many scenes for tests/fuzz_scene.py, each in a child forked from this
// process: starting plydem costs about half a second of the dynamic loader (its deal.II
// dependencies are bound at load, some 320 000 symbols), which a fork pays once. A
// child does what `plydem --check SCENE` or `plydem --quiet --threads 1 SCENE` does
// (read_scene, then check_scene or run_scene, exit codes as in source/main.cc) and is
// stopped by SIGALRM after a time limit.
//
// stdin: one case a line, "check|run DIRECTORY SCENE LOG" (LOG.out and LOG.err take
// its standard output and error); stdout: "EXIT_CODE SIGNAL" a line, in order.
#include <plydem/driver/run.h>
#include <plydem/scene/parameters.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

namespace
{
constexpr unsigned int time_limit = 30; // seconds

int
run_case(const std::string &mode, const std::string &scene_file)
{
  using namespace plydem;
  RunOptions options;
  options.threads = 1;
  options.quiet = true;
  return execute_scene(scene_file, mode == "check", options);
}

void
redirect(const std::string &file, const int fd)
{
  const int f = open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (f >= 0)
  {
    dup2(f, fd);
    close(f);
  }
}
} // namespace

int
main()
{
  for (std::string line; std::getline(std::cin, line);)
  {
    std::istringstream in(line);
    std::string mode, directory, scene, log;
    in >> mode >> directory >> scene >> log;
    std::cout.flush();
    const pid_t pid = fork();
    if (pid == 0)
    {
      redirect(log + ".out", 1);
      redirect(log + ".err", 2);
      alarm(time_limit);
      const int code = chdir(directory.c_str()) == 0 ? run_case(mode, scene) : 127;
      std::cout.flush();
      std::cerr.flush();
      std::fflush(nullptr);
      _exit(code);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    std::cout << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << " "
              << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << std::endl;
  }
  return 0;
}
