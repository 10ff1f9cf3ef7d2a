#pragma once
/**
 * @file
 * Interfaces inside one ply: after a rebuild has duplicated the vertices of a set of
 * faces, the two coincident sides are joined again point to point (the crack faces of
 * the paper's section 2, which a law may then open). Nodal points: one per node of
 * side a, paired with its twin on side b, weighted by the integral of its shape
 * function over the faces of side a.
 */
#include <plydem/interface/interface_builder.h>
#include <plydem/mesh/laminate_mesh.h>

#include <vector>

namespace plydem
{
class Ply;

/**
 * Pairs the nodes of the faces of side a of @p pairs with their twins on side b
 * (the node of the partner face at the same reference position). The frame is the
 * reference face frame, normal from side a to side b. Throws ExcMessage when a node
 * has no twin or the faces differ in shape.
 */
PairedInterface
tie_faces(const Ply &ply, const std::vector<FacePair> &pairs);
} // namespace plydem
