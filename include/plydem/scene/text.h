#pragma once
/// @file Small text helpers of the scene reader.
#include <string>
#include <vector>

namespace plydem
{
/// The whole of @p text as a number; false if it is not one (nothing else allowed).
bool
parse_number(const std::string &text, double &value);

/// Splits at @p separator and trims blanks; a trailing separator gives an empty item.
std::vector<std::string>
split_trimmed(const std::string &text, char separator);
} // namespace plydem
