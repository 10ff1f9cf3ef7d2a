#pragma once
/**
 * @file
 * Interface laws of debonding plies at one interface point, as pure functions (state
 * in, state out; no deal.II, no mesh): the coupled mode I/II bilinear damage law of
 * Mi et al. (paper eqs. 7-19) and the Benzeggagh-Kenane mixed-mode bilinear law of
 * Camanho & Davila (NASA/TM-2002-211737), both with penalty contact in compression and,
 * once fully debonded, incremental Coulomb friction.
 *
 * Gaps and tractions are in the local frame: component 0 normal (opening positive),
 * 1 and 2 tangential. Units: m, Pa, J/m^2.
 */
namespace plydem
{
/// Parameters of an interface law; derived quantities are computed by finalise().
struct CohesiveParameters
{
  enum class Law
  {
    mi_crisfield,
    benzeggagh_kenane
  } law = Law::mi_crisfield;
  double strength_normal = 0;  ///< sigma_bar_N, Pa
  double strength_shear = 0;   ///< sigma_bar_T, Pa
  double G_Ic = 0;             ///< J/m^2
  double G_IIc = 0;            ///< J/m^2
  double stiffness_normal = 0; ///< E_N = sigma_bar_N / g0_N (undamaged), Pa/m
  double stiffness_shear = 0;  ///< E_T = sigma_bar_T / g0_T; B-K uses stiffness_normal for both
  double contact_normal = 0;   ///< alpha_N: penalty in compression, Pa/m
  double contact_shear = 0;    ///< alpha_T: stick penalty after debonding, Pa/m
  double friction = 0;         ///< Coulomb coefficient mu
  /// The fraction f of alpha_N and alpha_T that a fully debonded point keeps: the contact
  /// penalty of a point is alpha_N (1 - S_N (1 - f)), from alpha_N intact to f alpha_N
  /// debonded, so the step between opening and contact stiffness is never more than
  /// f alpha_N. Faces that touch and part again gain energy under central differences
  /// unless that step is small against what the time step resolves (doc/theory.md §4b,
  /// "Contact of damaged and debonded faces").
  double released_fraction = 1;
  double eta = 1;              ///< Benzeggagh-Kenane exponent
  /// Points start on the onset surface with the energy of their spring there (released
  /// at onset from a tie, solver/ties.h), which the softening releases as well: every
  /// final gap is that of the fracture energies plus the onset gap, 2 G / sigma + g0
  /// (mixed-mode B-K: 2 G_c(B) / (K dm0) + dm0), so that the body gives G_c per area in
  /// every mode for a proportional opening (doc/theory.md §4c).
  bool starts_at_onset = false;
  /// Contact and friction of debonded points by the impulses of the kinematic contact
  /// (solver/released_contact.h): the law then carries nothing once a point is
  /// debonded. Its own penalty would act on the law's gap, which re-pairing offsets
  /// from the faces' separation the impulses see, and push faces apart that are not
  /// touching.
  bool contact_by_impulses = false;

  // Derived (finalise()).
  double g0_normal = 0, g0_shear = 0;     ///< onset gaps
  double gmax_normal = 0, gmax_shear = 0; ///< final gaps in pure modes (eqs. 8-9)
  double released_normal = 0, released_shear = 0; ///< f alpha_N, f alpha_T

  /// Computes the derived gaps; throws (ExcMessage) for inconsistent data, e.g. a final
  /// gap not beyond the onset gap (2 G_c / sigma_bar <= sigma_bar / E).
  void
  finalise();
};

/// History of one interface point.
struct CohesiveState
{
  double damage_driver = 0; ///< Mi-Crisfield: kappa_max (eq. 12); B-K: damage d_max
  double slip[2] = {0, 0};  ///< stored tangential slip once debonded
  double dissipated = 0;    ///< fracture energy released so far, J/m^2
  double friction_work = 0; ///< J/m^2
  /// Gap of the previous call: the release over a step is the secant stiffness lost
  /// times the product of the old and the new gap, the work the central-difference
  /// step actually does on the point (doc/theory.md §4b, "Energy").
  double last_gap[3] = {0, 0, 0};
  /// Tangential traction of the previous call (zero while past the edge): the
  /// frictional work of a step is the trapezoid of the traction over the slip.
  double last_shear_traction[2] = {0, 0};
  // The flags together at the end: 88 bytes a point, which every step streams.
  bool debonded = false;
  /// Set by the interface kernel when the point has slid away from its partner point;
  /// the solver re-pairs it and clears the flag.
  bool repair = false;
  /// The point has slid past the edge of the other ply: no traction until a re-pairing
  /// finds a face under it again.
  bool past_edge = false;
  /// Held by a kinematic tie (intact, `Intact points = tie`): no law, no traction from
  /// the gap; released at onset (solver/ties.h).
  bool tied = false;
};

/// What a law evaluation reports besides the traction.
struct CohesiveResponse
{
  double traction[3];
  double stored_energy; ///< recoverable energy density at this gap, J/m^2
  double mode_mixity;   ///< G_II / (G_I + G_II) of the current gap (0 pure mode I)
  double damage;        ///< 0 intact ... 1 debonded (normal component for Mi-Crisfield)
  /// The energy a step across g_N = 0 between stiffnesses k_old and k_new creates: the
  /// change of stored energy minus the trapezoidal work done on the point,
  /// ½ (k_new - k_old) g_old g_new (the kink of the contact law inside a step, doc/
  /// theory.md §4b), J/m^2, for diagnosis: it is not booked, so it is part of the energy
  /// balance error; 0 on other steps.
  double contact_error;
};

/**
 * Traction for the local gap @p gap given the history @p state, which is advanced
 * (irreversible damage, friction slip, dissipated energy). Call once per step.
 */
CohesiveResponse
cohesive_traction(const CohesiveParameters &parameters, const double gap[3], CohesiveState &state);

/// Damage of a point for output: 0 intact ... 1 debonded (Mi-Crisfield: S_N(kappa_max),
/// eq. 15; Benzeggagh-Kenane: d).
double
damage_of(const CohesiveParameters &parameters, const CohesiveState &state);

/**
 * Fracture energy per unit area that a proportional opening with mode ratio
 * g_T / g_N = @p shear_over_normal dissipates until full debonding, as the law implies
 * (derived in doc/theory.md); for checks and reports.
 */
double
proportional_fracture_energy(const CohesiveParameters &parameters, double shear_over_normal);
} // namespace plydem
