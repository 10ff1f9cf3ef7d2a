#pragma once
/// @file The exception of bad input, thrown by every layer that reads the scene.
#include <stdexcept>

namespace plydem
{
/// Bad input: the message names the file, the entry, its value and what is allowed.
/// The command line turns it into exit code 2, before anything is written.
struct InputError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};
} // namespace plydem
