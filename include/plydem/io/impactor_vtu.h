#pragma once
/**
 * @file
 * The rigid impactor as a triangulated surface in a VTU file (impactor.pvd), at its
 * current height, with the contact force on it as a field: ParaView shows it beside
 * the plies.
 */
#include <plydem/scene/scene.h>

#include <string>

namespace plydem
{
/// Writes the surface of @p spec with its lowest point at @p tip_z to @p path (whole or
/// not at all); @p force, the contact force on it (N, +z up), goes in as a field.
void
write_impactor_vtu(const std::string &path, const ImpactorSpec &spec, double tip_z, double force);
} // namespace plydem
