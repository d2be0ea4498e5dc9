/* fields.h -- the one table of per-particle arrays (internal).
 *
 * Every per-particle array of the context is one row here.  The rows
 * generate the context members (disph_internal.h), the allocation and the
 * release (particles.c, context.c), the re-sort along the space-filling
 * curve (cells.c), the public field names, component counts and flags
 * (context.c) and the get/set dispatch with its validation (particles.c);
 * a public field also has a row of DISPH_FIELD_META below (units,
 * description, snapshot name).  Adding an internal array is one row, a
 * public field one row in each table plus its enum value in disph.h; the
 * counts are checked at compile time (context.c).
 *
 * DISPH_DOUBLE_ARRAYS(X): X(member, ncomp, field id or -1, name, kind, check, need, fill)
 *   kind   STATE   an input kept for every particle (valid without a pass),
 *                  always moved by the re-sort
 *          DENS    made by the density pass
 *          FORCE   made by the force pass
 *          (DENS and FORCE arrays are moved by the re-sort only when some of
 *          their values survive the next pass: an active subset)
 *   check  what disph_set_field accepts: POSITION (finite, inside the
 *          periodic box), FINITE, POSITIVE (finite, > 0), NOSET (read only)
 *   need   when the array exists: ALWAYS (allocated with the particles), or
 *          only while the configuration uses it: WEIGHT (a scheme with an
 *          evolved weight, gdisph and disph_eos), SWITCH (a viscosity
 *          switch), CULLEN (the Cullen & Dehnen switch), DIVCURL (div v and
 *          curl v: the Balsara factor in 2D / 3D, or a switch), GRADHF (the
 *          grad-h factor f: grad-h with h from the formulation's weights;
 *          otherwise every pass gives f = 1), GRADHG (the pair grad-h term
 *          G: grad-h with a number-density h; otherwise G = 0).  Such an array is
 *          NULL until needed (disph_fields_ensure at every compute call, or
 *          a write that allocates it: set_field, ghost unpack), and a NULL
 *          array reads as `fill` everywhere (get_field, checkpoints, ghost
 *          records): the value it holds from its allocation until written.
 *          Once allocated it stays (changing the configuration back keeps
 *          its values, as before).
 *          EOSP (P: held for the schemes whose pressure comes from the EOS,
 *          ssph, gdisph, disph_eos, or once written; for disph, whose pass
 *          computes P = (gamma - 1) q, an absent P reads as that, computed
 *          from S where read: disph_P, not as a fill value).
 *          DERIVED: never held, its values computed where read (dt, the
 *          Courant step CFL 2h/vsig from h and vsig: disph_courant_dt; in
 *          checkpoints and ghost records as computed, ignored when loaded)
 *   fill   that value (eu, ev: the ideal gas's 1 until a density pass; f: 1,
 *          the value every pass gives it where it is not needed)
 * DISPH_INT_ARRAYS(X): X(member, field id, name, kind) -- int32 state.
 *
 * DISPH_FIELD_META(X): X(field id, units, snapshot name, output, description)
 * -- what the metadata queries of disph.h give for each public field
 * (disph_field_units, _snapshot_name, _description, _flags; the flags'
 * other bits come from the rows above), one row per field id in id order
 * (checked at compile time in context.c).  A field is then one row above,
 * one row here and its enum value in disph.h.
 *   units     the dimension string (disph.h: "M", "L", "T" with integer
 *             exponents, "1" dimensionless, "" depends on the configuration)
 *   snapshot  the dataset name in a SWIFT-layout snapshot, unique
 *   output    OUTPUT (written to snapshots) or NOOUTPUT
 */
#ifndef DISPH_FIELDS_H
#define DISPH_FIELDS_H

#define DISPH_PUBLIC_DOUBLE_ARRAYS(X)                                         \
  X(pos, 3, DISPH_FIELD_POS, "pos", STATE, POSITION, ALWAYS, 0.0)         \
  X(vel, 3, DISPH_FIELD_VEL, "vel", STATE, FINITE, ALWAYS, 0.0)           \
  X(mass, 1, DISPH_FIELD_MASS, "mass", STATE, POSITIVE, ALWAYS, 0.0)      \
  X(u, 1, DISPH_FIELD_U, "u", STATE, POSITIVE, ALWAYS, 0.0)               \
  X(h, 1, DISPH_FIELD_H, "h", STATE, POSITIVE, ALWAYS, 0.0)               \
  X(acc, 3, DISPH_FIELD_ACC, "acc", FORCE, NOSET, ALWAYS, 0.0)            \
  X(dudt, 1, DISPH_FIELD_DUDT, "dudt", FORCE, NOSET, ALWAYS, 0.0)         \
  X(rho, 1, DISPH_FIELD_RHO, "rho", DENS, POSITIVE, ALWAYS, 0.0)          \
  X(S, 1, DISPH_FIELD_Q, "q", DENS, POSITIVE, ALWAYS, 0.0)                \
  X(P, 1, DISPH_FIELD_P, "p", DENS, POSITIVE, EOSP, 0.0)                  \
  X(cs, 1, DISPH_FIELD_CS, "cs", DENS, POSITIVE, ALWAYS, 0.0)             \
  X(f, 1, DISPH_FIELD_GRADH, "gradh", DENS, POSITIVE, GRADHF, 1.0)        \
  X(nngb, 1, DISPH_FIELD_NNGB, "nngb", DENS, NOSET, ALWAYS, 0.0)          \
  X(vsig, 1, DISPH_FIELD_VSIG, "vsig", FORCE, NOSET, ALWAYS, 0.0)         \
  X(dt, 1, DISPH_FIELD_DT, "dt", FORCE, NOSET, DERIVED, 0.0)              \
  X(balsara, 1, DISPH_FIELD_BALSARA, "balsara", DENS, FINITE, ALWAYS, 0.0) \
  X(divv, 1, DISPH_FIELD_DIVV, "divv", DENS, NOSET, DIVCURL, 0.0)          \
  X(curlv, 1, DISPH_FIELD_CURLV, "curlv", DENS, NOSET, DIVCURL, 0.0)       \
  X(Z, 1, DISPH_FIELD_Z, "z", STATE, POSITIVE, WEIGHT, 0.0)               \
  X(G, 1, DISPH_FIELD_GRADH_G, "gradh_g", DENS, FINITE, GRADHG, 0.0)      \
  X(alpha, 1, DISPH_FIELD_ALPHA, "alpha", STATE, FINITE, SWITCH, 0.0)

/* internal arrays (no field id) */
#define DISPH_INTERNAL_DOUBLE_ARRAYS(X)                                  \
  /* the volume rate d ln dV/dt of the last force pass */                \
  X(dlnz, 1, -1, NULL, FORCE, NOSET, WEIGHT, 0.0)                         \
  /* from the EOS: P / rho and the weight-kick exponents (GDISPH, DISPH_EOS) */ \
  X(prho, 1, -1, NULL, DENS, NOSET, WEIGHT, 0.0)                          \
  X(eu, 1, -1, NULL, DENS, NOSET, WEIGHT, 1.0)                            \
  X(ev, 1, -1, NULL, DENS, NOSET, WEIGHT, 1.0)                            \
  /* Cullen & Dehnen switch: tr(S S^T) of the velocity shear and R */   \
  X(shear2, 1, -1, NULL, DENS, NOSET, CULLEN, 0.0)                        \
  X(Rdiv, 1, -1, NULL, DENS, NOSET, CULLEN, 0.0)

#define DISPH_DOUBLE_ARRAYS(X) DISPH_PUBLIC_DOUBLE_ARRAYS(X) DISPH_INTERNAL_DOUBLE_ARRAYS(X)

#define DISPH_INT_ARRAYS(X)                              \
  X(flags, DISPH_FIELD_FLAGS, "flags", STATE)          \
  X(mat, DISPH_FIELD_MATERIAL, "material", STATE)

/* clang-format off */
#define DISPH_FIELD_META(X)                                                                        \
  X(DISPH_FIELD_POS, "L", "Coordinates", OUTPUT, "Positions of the particles")                    \
  X(DISPH_FIELD_VEL, "L T^-1", "Velocities", OUTPUT, "Velocities of the particles")               \
  X(DISPH_FIELD_MASS, "M", "Masses", OUTPUT, "Masses of the particles")                           \
  X(DISPH_FIELD_U, "L^2 T^-2", "InternalEnergies", OUTPUT,                                        \
    "Specific internal energies of the particles")                                                \
  X(DISPH_FIELD_H, "L", "DisphSmoothingLengths", OUTPUT,                                          \
    "libdisph smoothing lengths h (kernel support radius 2h)")                                    \
  X(DISPH_FIELD_ACC, "L T^-2", "Accelerations", OUTPUT,                                           \
    "Hydrodynamic plus external accelerations")                                                   \
  X(DISPH_FIELD_DUDT, "L^2 T^-3", "InternalEnergyRates", OUTPUT,                                  \
    "Rates of change of the specific internal energy")                                            \
  X(DISPH_FIELD_RHO, "M L^-3", "Densities", OUTPUT, "Densities (SSPH: sum m W; DISPH: q/u)")      \
  X(DISPH_FIELD_Q, "M L^-1 T^-2", "EnergyDensities", OUTPUT,                                      \
    "Internal-energy densities q (DISPH: sum m u W; SSPH: rho u)")                                \
  X(DISPH_FIELD_P, "M L^-1 T^-2", "Pressures", OUTPUT, "Pressures of the particles")              \
  X(DISPH_FIELD_CS, "L T^-1", "SoundSpeeds", OUTPUT, "Sound speeds")                              \
  X(DISPH_FIELD_GRADH, "1", "GradhFactors", OUTPUT,                                              \
    "grad-h correction factors f (1 without grad-h)")                                             \
  X(DISPH_FIELD_NNGB, "1", "NeighbourNumbers", OUTPUT,                                            \
    "Particles within the support radius 2h, self included")                                      \
  X(DISPH_FIELD_VSIG, "L T^-1", "SignalVelocities", OUTPUT,                                       \
    "Maximal signal velocities over the neighbours")                                              \
  X(DISPH_FIELD_DT, "T", "TimeSteps", OUTPUT, "Courant time steps CFL 2h / v_sig")                \
  X(DISPH_FIELD_BALSARA, "1", "BalsaraSwitches", OUTPUT,                                          \
    "Balsara switch values (1 when the switch is off)")                                           \
  X(DISPH_FIELD_DIVV, "T^-1", "VelocityDivergences", OUTPUT, "SPH velocity divergences")          \
  X(DISPH_FIELD_CURLV, "T^-1", "VelocityCurls", OUTPUT, "Magnitudes of the SPH velocity curls")   \
  X(DISPH_FIELD_FLAGS, "1", "Flags", OUTPUT,                                                      \
    "libdisph particle flags (bit 0: fixed wall particle)")                                       \
  X(DISPH_FIELD_Z, "", "DisphZ", OUTPUT,                                                          \
    "Evolved weights: GDISPH's Z = (P + P_REF)^zeta dV, DISPH_EOS's Y = (P + P_REF) dV "          \
    "(units pressure^zeta L^3)")                                                                  \
  X(DISPH_FIELD_GRADH_G, "", "GradhPairTerms", OUTPUT,                                            \
    "G of the pair grad-h factor f_ij = 1 - G_i / w_j of a number-density h "                     \
    "(units of the formulation's weight w: m, m u, Z)")                                           \
  X(DISPH_FIELD_MATERIAL, "1", "MaterialIDs", OUTPUT,                                             \
    "Material ids, selecting each particle's equation of state")                                  \
  X(DISPH_FIELD_ALPHA, "1", "ViscosityParameters", OUTPUT,                                        \
    "Switched artificial-viscosity parameters alpha")
/* clang-format on */

/* the `need` column */
enum {
  DISPH_NEED_ALWAYS = 0,
  DISPH_NEED_WEIGHT,
  DISPH_NEED_SWITCH,
  DISPH_NEED_CULLEN,
  DISPH_NEED_DIVCURL,
  DISPH_NEED_GRADHF,
  DISPH_NEED_GRADHG,
  DISPH_NEED_DERIVED,
  DISPH_NEED_EOSP
};

/* Counts, checked against DISPH_NFIELD in context.c. */
#define DISPH_COUNT_I(m, id, name, kind) +1
#define DISPH_COUNT_D(m, nc, id, name, kind, check, need, fill) +1
#define DISPH_COUNT_META(id, units, snap, output, desc) +1
enum {
  DISPH_N_PUBLIC_DOUBLE = 0 DISPH_PUBLIC_DOUBLE_ARRAYS(DISPH_COUNT_D),
  DISPH_N_META = 0 DISPH_FIELD_META(DISPH_COUNT_META),
  DISPH_N_INT = 0 DISPH_INT_ARRAYS(DISPH_COUNT_I),
  DISPH_N_DOUBLE = 0 DISPH_DOUBLE_ARRAYS(DISPH_COUNT_D)
};

/* C99 static assertion. */
#define DISPH_STATIC_ASSERT(cond, tag) typedef char disph_static_assert_##tag[(cond) ? 1 : -1]

#endif
