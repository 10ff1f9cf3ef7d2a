#pragma once
/**
 * @file
 * The geometry of one interface face without the element library: its Lagrange shape
 * functions at unit-face coordinates and the closest point of a face to a point. Plain
 * data and pure functions, used by the pairing in the reference configuration and by
 * the re-pairing in the current one.
 */
#include <array>

namespace plydem
{
/**
 * Shape functions of a face and their derivatives at unit-face coordinates (r, s): the
 * Lagrange basis of degree @p degree (1 or 2) through the @p n face nodes at unit
 * coordinates @p unit ([b][2]), on a quadrilateral ([0,1]^2) or a triangle (r, s >= 0,
 * r + s <= 1). For pairing and re-pairing without the element library.
 */
void
face_shape(unsigned int n,
           const double *unit,
           unsigned int degree,
           bool triangle,
           double r,
           double s,
           double *N,
           double *dN_dr,
           double *dN_ds);

/**
 * Closest point to @p x on a face of @p n nodes at @p xyz ([b][3]) with unit-face
 * coordinates @p unit ([b][2]) and Lagrange shape functions of @p degree: Gauss-Newton on
 * the face's own geometry from its centre. Sets (r, s) and the distance; true when the
 * foot lies on the face.
 */
bool
project_on_face(unsigned int n,
                const double *unit,
                unsigned int degree,
                bool triangle,
                const double *xyz,
                const std::array<double, 3> &x,
                double &r,
                double &s,
                double &distance);
} // namespace plydem
