/*
 * disph.h -- the public interface of libdisph, and its manual.
 *
 * libdisph computes smoothed particle hydrodynamics (SPH) forces for gas and
 * condensed matter: standard density-energy SPH (SSPH), the
 * density-independent SPH (DISPH) of Saitoh & Makino (2013, ApJ 768, 44),
 * generalised DISPH (GDISPH, the smoothed y = sum Z W with an evolved
 * Z ~ P^zeta dV; see DISPH_FIELD_Z) and DISPH for any equation of state
 * (DISPH_EOS, Hosono, Saitoh & Makino 2013), each with or without grad-h
 * terms; per-material equations of state (ideal, isothermal, stiffened gas,
 * Tillotson, a caller's callback); Monaghan (1997) signal-velocity artificial
 * viscosity with an optional Balsara (1995) switch and per-particle viscosity
 * switches (Morris & Monaghan 1997, Cullen & Dehnen 2010).  A kick-drift-kick
 * leapfrog integrator, with one global or individual power-of-two time steps
 * (Saitoh & Makino 2009 limiter), is included so that a C caller can run a
 * whole simulation; checkpoints restart it exactly.
 *
 * ---------------------------------------------------------------------------
 * Conventions
 * ---------------------------------------------------------------------------
 * Units      : any consistent set; the library never converts.  G is not used.
 * Precision  : double everywhere.
 * Arrays     : caller-owned plain double arrays, one per field.  Scalars have
 *              shape (n), vectors shape (n,3) row-major (x0 y0 z0 x1 y1 z1 ...),
 *              which is exactly a C-contiguous numpy array.  Vectors always
 *              have three components, also in 1D and 2D (unused components are
 *              ignored on input and written as 0 on output).
 * Ownership  : the library copies what it is given.  It never keeps a pointer
 *              to a caller's array after a call returns, never modifies an
 *              input array, and writes an output array only when the call
 *              succeeds (on failure the output is untouched).
 * h          : the smoothing length h has kernel support radius 2h for every
 *              kernel (the Monaghan / Gadget-2 "2h" convention that the seeds'
 *              DISPH constraint uses).  SWIFT's h_swift = 2h / gamma_K
 *              (gamma_K = 1.825742 cubic, 1.936492 Wendland C2, 2.207940 C4,
 *              2.449490 C6, all in 3D).
 * Neighbours : the smoothing length of particle i solves
 *                  C_D (2 h_i)^D  n_i(h_i) = N_ngb,  n_i = sum_j W(r_ij, h_i)
 *              with C_D = 2, pi, 4 pi / 3 for D = 1, 2, 3 (the number
 *              density: DISPH_H_WEIGHT_NUMBER, the default since 0.2; with
 *              DISPH_H_WEIGHT_SCHEME, C_D (2h)^D S_i / w_i = N_ngb with the
 *              formulation's weight w: m for SSPH, U = m u for DISPH, Z for
 *              GDISPH and DISPH_EOS).  This is SWIFT's weighted neighbour
 *              number (48 is SWIFT's default).
 * Box        : an axis is open or periodic.  A periodic axis spans
 *              [BOX_MIN, BOX_MAX); every particle must lie inside it and the
 *              minimum image is used.  Open axes ignore the box.
 *
 * ---------------------------------------------------------------------------
 * How to use (plan, then execute)
 * ---------------------------------------------------------------------------
 *   disph_ctx *ctx = disph_ctx_create();
 *   disph_ctx_set_param(ctx, DISPH_PARAM_DIM, 3);
 *   disph_ctx_set_param(ctx, DISPH_PARAM_SCHEME, DISPH_SCHEME_DISPH);
 *   disph_set_particles(ctx, n, pos, vel, mass, u, h); // copies, builds cells
 *   disph_compute_density(ctx);                        // solves h, q / rho
 *   disph_compute_forces(ctx);                         // acceleration, du/dt
 *   disph_get_field(ctx, DISPH_FIELD_ACC, n, acc);     // (n,3) out
 *   disph_get_field(ctx, DISPH_FIELD_DUDT, n, dudt);   // (n) out
 *   disph_ctx_free(ctx);
 * Once disph_set_particles() has succeeded, the compute calls fail only on a
 * smoothing length that does not converge (NOT_CONVERGED), an invalid call
 * order (STATE), a parameter or material the formulation cannot take (PARAM,
 * UNSUPPORTED), a non-physical state -- a non-finite output, an EOS that
 * fails, P + P_REF <= 0 (NONPHYSICAL) -- or memory (NOMEM); each names the
 * particle or parameter in disph_ctx_last_error().
 *
 * ---------------------------------------------------------------------------
 * Thread safety
 * ---------------------------------------------------------------------------
 * Distinct contexts may be used concurrently from different threads; one
 * context must not be used by two threads at once.  Functions that take no
 * context are thread-safe.  The compute functions are internally parallel with
 * OpenMP; the thread count is DISPH_PARAM_NUM_THREADS (0 = the OpenMP
 * default).  All loops gather (each particle sums over its own neighbours in
 * a fixed order), so every result is bitwise identical for any thread count.
 *
 * ---------------------------------------------------------------------------
 * Extensibility (why the interface looks like this)
 * ---------------------------------------------------------------------------
 * Parameters and per-particle fields are addressed by numbered enums that are
 * append-only and never renumbered, so formulations, EOS data or evolved
 * quantities added later are new enum values, not new signatures.  The active
 * list (disph_set_active) restricts computation to a subset while every
 * particle is still read as a neighbour: that is how individual time steps
 * and caller-supplied read-only ghost particles (MPI) fit.
 */
#ifndef DISPH_H
#define DISPH_H

#include <stddef.h>
#include <stdint.h>

#define DISPH_VERSION_MAJOR 0
#define DISPH_VERSION_MINOR 4
#define DISPH_VERSION_PATCH 0
#define DISPH_VERSION_NUMBER \
  (DISPH_VERSION_MAJOR * 10000 + DISPH_VERSION_MINOR * 100 + DISPH_VERSION_PATCH)
/* Incremented whenever a binary-incompatible change is made; it is the soname. */
#define DISPH_ABI_VERSION 1

#if defined(_WIN32)
#define DISPH_API __declspec(dllexport)
#elif defined(__GNUC__) && __GNUC__ >= 4
#define DISPH_API __attribute__((visibility("default")))
#else
#define DISPH_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* DISPH_CDEF_BEGIN */

/* ---- Return codes (values pinned) ---------------------------------------- */
enum disph_status {
  DISPH_OK = 0,
  DISPH_ERR_INVALID_ARG = 1,   /* NULL pointer, n = 0, NaN/inf, m/h/u <= 0, outside box */
  DISPH_ERR_NOMEM = 2,         /* allocation failed                                   */
  DISPH_ERR_NOT_CONVERGED = 3, /* smoothing-length iteration failed for a particle     */
  DISPH_ERR_STATE = 4,         /* call order: e.g. forces before density              */
  DISPH_ERR_PARAM = 5,         /* unknown parameter id or value out of range          */
  DISPH_ERR_UNSUPPORTED = 6,   /* valid request this build/version does not provide    */
  DISPH_ERR_NONPHYSICAL = 7    /* evolution produced u <= 0, NaN, or similar           */
};

/* ---- Formulations (DISPH_PARAM_SCHEME) ---------------------------------- */
enum disph_scheme {
  DISPH_SCHEME_SSPH = 0,  /* standard density-energy SPH                          */
  DISPH_SCHEME_DISPH = 1, /* Saitoh & Makino (2013) DISPH, zeta = 1, y = q = P/(g-1) */
  DISPH_SCHEME_GDISPH = 2, /* generalised DISPH, y = sum Z W, Z ~ (P + P_REF)^zeta dV
                              evolved (DISPH_PARAM_ZETA, DISPH_FIELD_Z)  Since 0.2 */
  DISPH_SCHEME_DISPH_EOS = 3 /* DISPH for any EOS (Hosono, Saitoh & Makino 2013):
                              y = sum Y W, Y = (P + P_REF) dV evolved in DISPH_FIELD_Z,
                              rho = m y / Y, P = P_EOS(rho, u).  A preset, not a
                              formulation of its own: GDISPH with zeta fixed at 1,
                              bit for bit GDISPH at DISPH_PARAM_ZETA = 1 (which it
                              ignores); a switch to or from it restarts Z
                              (DISPH_SCHEME_INFO_PRESET_OF)  Since 0.3           */
};

/* ---- Kernels (DISPH_PARAM_KERNEL); support radius 2h for each ---------- */
enum disph_kernel {
  DISPH_KERNEL_CUBIC = 0,       /* M4 cubic spline                 */
  DISPH_KERNEL_WENDLAND_C2 = 1,
  DISPH_KERNEL_WENDLAND_C4 = 2,
  DISPH_KERNEL_WENDLAND_C6 = 3
};

/* ---- Parameters (append-only numbering; 1000+ is experimental) ---------- */
/* Every parameter is a double; integer-valued ones must be whole numbers.   */
enum disph_param {
  DISPH_PARAM_DIM = 1,          /* 1, 2 or 3                       default 3     */
  DISPH_PARAM_SCHEME = 2,       /* enum disph_scheme               default DISPH */
  DISPH_PARAM_GRADH = 3,        /* 0 or 1: grad-h terms            default 1     */
  DISPH_PARAM_KERNEL = 4,       /* enum disph_kernel               default CUBIC */
  DISPH_PARAM_NGB = 5,          /* target N_ngb; 0 = per kernel and D default 0 */
  DISPH_PARAM_GAMMA = 6,        /* adiabatic index, (1, 10]        default 5/3   */
  DISPH_PARAM_AV_ALPHA = 7,     /* viscosity alpha; 0 switches AV off  default 1 */
  DISPH_PARAM_AV_BETA = 8,      /* v_sig = c_i + c_j - beta w_ij   default 3     */
  DISPH_PARAM_AV_BALSARA = 9,   /* 0 or 1: Balsara switch (D >= 2) default 0     */
  DISPH_PARAM_H_TOL = 10,       /* relative tolerance of h solve   default 1e-6  */
  DISPH_PARAM_H_MAX_ITER = 11,  /* iterations before NOT_CONVERGED default 100   */
  DISPH_PARAM_CFL = 12,         /* dt_i = CFL 2h_i / vsig_i        default 0.3   */
  DISPH_PARAM_C_FORCE = 13,     /* dt <= C_FORCE sqrt(2h / |a|)    default 0.25  */
  DISPH_PARAM_NUM_THREADS = 14, /* OpenMP threads, 0 = default     default 0     */
  DISPH_PARAM_BOX_MIN_X = 15,   /* periodic box lower corner       default 0     */
  DISPH_PARAM_BOX_MIN_Y = 16,
  DISPH_PARAM_BOX_MIN_Z = 17,
  DISPH_PARAM_BOX_MAX_X = 18,   /* periodic box upper corner       default 1     */
  DISPH_PARAM_BOX_MAX_Y = 19,
  DISPH_PARAM_BOX_MAX_Z = 20,
  DISPH_PARAM_PERIODIC_X = 21,  /* 0 open, 1 periodic              default 0     */
  DISPH_PARAM_PERIODIC_Y = 22,
  DISPH_PARAM_PERIODIC_Z = 23,
  DISPH_PARAM_EXT_ACC_X = 24,   /* constant external acceleration  default 0     */
  DISPH_PARAM_EXT_ACC_Y = 25,
  DISPH_PARAM_EXT_ACC_Z = 26,
  DISPH_PARAM_C_ENERGY = 27,    /* dt <= C_ENERGY u / |du/dt| (du/dt < 0) def 0.3 */
  DISPH_PARAM_U_FLOOR = 28,     /* u floor in the integrator, 0 = none  default 0 */
  DISPH_PARAM_H_WEIGHT = 29,    /* enum disph_h_weight: what h is solved from  default 1 (0 before 0.2) */
  DISPH_PARAM_ZETA = 30,        /* GDISPH zeta, (0, 1]; setting it re-initialises Z  default 0.1 */
  DISPH_PARAM_P_FLOOR = 31,     /* EOS pressures below it are raised to it and counted
                                   (DISPH_STAT_P_FLOORED)  default 0  Since 0.3 */
  DISPH_PARAM_P_REF = 32,       /* offset of the smoothed pressure of GDISPH and
                                   DISPH_EOS: Z = (P + P_REF)^zeta dV, >= 0.  The
                                   evolved Z runs away where rho dP/drho / (P + P_REF)
                                   is much above 1: a stiff EOS wants P_REF of the
                                   order of the largest bulk modulus K = rho dP/drho
                                   present (Tillotson: the largest A; stiffened gas:
                                   gamma P_inf); with P_REF = 0 a pressure floored to
                                   0 stops the pass  default 0  Since 0.3 */
  DISPH_PARAM_AV_SWITCH = 33,   /* enum disph_av_switch: per-particle alpha  default 0
                                   (constant AV_ALPHA)  Since 0.3 */
  DISPH_PARAM_AV_ALPHA_MIN = 34,/* floor of the switched alpha            default 0.02 */
  DISPH_PARAM_AV_ALPHA_MAX = 35,/* ceiling of the switched alpha          default 2    */
  DISPH_PARAM_AV_DECAY = 36,    /* l in the decay time tau = 2h / (l v), v = c (MORRIS)
                                   or v_sig (CULLEN); 0 = the switch's own (0.2, 0.1)
                                   default 0  Since 0.3 */
  DISPH_PARAM_DT_MIN = 37,      /* disph_step stops (DISPH_ERR_NONPHYSICAL, naming the
                                   particle, its neighbours and the criterion) if its
                                   step would be below this  default 0 (off)  Since 0.3 */
  DISPH_PARAM_DT_STALL = 38,    /* ... or below this fraction of the largest step taken
                                   since disph_set_particles (a stall)  default 1e-9,
                                   0 = off  Since 0.3 */
  DISPH_PARAM_TIMESTEPS = 39,   /* enum disph_timesteps: one global step or individual
                                   power-of-two steps  default 0 (global)  Since 0.3 */
  DISPH_PARAM_TIMESTEP_LIMITER = 40 /* individual steps: the Saitoh & Makino (2009)
                                   limiter (neighbours' steps within 4x, wake-up)
                                   default 1  Since 0.3 */
};

/* ---- Time steps (DISPH_PARAM_TIMESTEPS) --------------------------------- */
/* INDIVIDUAL: one disph_step advances every particle by dt_sys = min(dt_max, */
/* the largest step any particle asks for), each on a power-of-two           */
/* subdivision dt_sys / 2^b (b <= DISPH_MAX_BIN) no longer than its own step; */
/* a density and force pass runs, per substep, only for the particles whose   */
/* steps end there (neighbours read everyone's predicted state).  With the    */
/* limiter, neighbouring steps differ by at most 4x and a particle whose      */
/* neighbour starts a much shorter step is woken at once (Saitoh & Makino     */
/* 2009, needed for point explosions).  Momentum and energy are then          */
/* conserved to the integration error, not to round-off.  DISPH_STAT_SUBSTEPS */
/* and DISPH_STAT_UPDATES give the work of the last call.                     */
enum disph_timesteps {
  DISPH_TIMESTEPS_GLOBAL = 0,
  DISPH_TIMESTEPS_INDIVIDUAL = 1
};
#define DISPH_MAX_BIN 24

/* ---- Viscosity switches (DISPH_PARAM_AV_SWITCH) -------------------------- */
/* Each particle carries alpha_i (DISPH_FIELD_ALPHA, evolved by disph_step;  */
/* unless set it starts at AV_ALPHA for MORRIS, which raises alpha only on   */
/* the compression time scale, and at AV_ALPHA_MIN for CULLEN, which raises  */
/* it within a step where the flow starts converging); the pair viscosity   */
/* uses the mean of                                                          */
/* alpha_i F_i (F the Balsara factor, 1 without it).  After each step's      */
/* density pass, before its forces (dt the step, H = 2h):                    */
/* MORRIS (Morris & Monaghan 1997), implicit:                                */
/*   alpha <- (alpha + dt amin/tau + S dt amax) / (1 + dt/tau + S dt),        */
/*   S = max(-div v, 0), tau = H / (l c)                                     */
/* CULLEN (Cullen & Dehnen 2010): A = xi max(-d(div v)/dt, 0) with d/dt the  */
/*   change of div v over the step, alpha_loc = amax H^2 A / (v_sig^2 + H^2 A); */
/*   alpha <- alpha_loc if larger, else decays to it as exp(-dt/tau),        */
/*   tau = H / (l v_sig); the limiter xi = |2 (1-R)^4 div v|^2 /              */
/*   (|2 (1-R)^4 div v|^2 + tr(S S^T)) (S the traceless shear of grad v, R =  */
/*   sum_j sign(div v_j) m_j W_ij / sum_j m_j W_ij with the div v of the last */
/*   pass) keeps alpha low in shear flows.  alpha >= AV_ALPHA_MIN always.     */
enum disph_av_switch {
  DISPH_AV_SWITCH_NONE = 0,
  DISPH_AV_SWITCH_MORRIS = 1,
  DISPH_AV_SWITCH_CULLEN = 2
};

/* ---- Smoothing-length constraint (DISPH_PARAM_H_WEIGHT) ----------------- */
/* NUMBER (the default since 0.2): the number density n_i = sum_j W(r_ij,   */
/*   h_i), C_D (2h)^D n_i = N_ngb (sphcode / Hopkins 2013 style).  h varies   */
/*   smoothly across a contact discontinuity and the neighbour count stays    */
/*   bounded where U jumps by orders of magnitude.  With grad-h the           */
/*   correction is the pair factor f_ij = 1 - G_i / w_j (Hopkins 2013)         */
/*   (DISPH_FIELD_GRADH_G).  For equal masses SSPH's h and f are those of  */
/*   SCHEME.                                                                   */
/* SCHEME (the default before 0.2): the formulation's own weight w (SSPH m,   */
/*   DISPH U = m u, GDISPH Z; the seeds' volume constraint).  For DISPH it     */
/*   makes h jump with u at a contact (by 2x in 2D at a 4:1 contrast); the     */
/*   hydrostatic square then mixes at the interface (Wendland C2, grad-h,     */
/*   n = 48: shape error 0.39 at t = 8, against 0.05 with NUMBER).            */
enum disph_h_weight {
  DISPH_H_WEIGHT_SCHEME = 0,
  DISPH_H_WEIGHT_NUMBER = 1
};

/* ---- Per-particle fields (append-only numbering) ------------------------ */
/* "in" fields are given with disph_set_particles() or disph_set_field();   */
/* "out" fields are read with disph_get_field() after the pass that makes   */
/* them.  Shapes: V = (n,3), S = (n).                                       */
enum disph_field {
  DISPH_FIELD_POS = 0,      /* V in/out  position (evolved by disph_step)      */
  DISPH_FIELD_VEL = 1,      /* V in/out  velocity                              */
  DISPH_FIELD_MASS = 2,     /* S in      mass > 0                              */
  DISPH_FIELD_U = 3,        /* S in/out  specific internal energy > 0          */
  DISPH_FIELD_H = 4,        /* S in/out  smoothing length (guess in, solved out) */
  DISPH_FIELD_ACC = 5,      /* V out     hydrodynamic (+ external) acceleration */
  DISPH_FIELD_DUDT = 6,     /* S out     du/dt                                 */
  DISPH_FIELD_RHO = 7,      /* S out     density used: SSPH sum m W; DISPH q/u */
  DISPH_FIELD_Q = 8,        /* S out     energy density: DISPH sum U W; SSPH rho u */
  DISPH_FIELD_P = 9,        /* S out     pressure                              */
  DISPH_FIELD_CS = 10,      /* S out     sound speed                           */
  DISPH_FIELD_GRADH = 11,   /* S out     grad-h factor f_i (1 without grad-h)  */
  DISPH_FIELD_NNGB = 12,    /* S out     particles (self included) within 2h_i */
  DISPH_FIELD_VSIG = 13,    /* S out     max signal velocity over neighbours   */
  DISPH_FIELD_DT = 14,      /* S out     Courant time step CFL 2h_i / vsig_i   */
                            /*           (DBL_MAX where vsig_i = 0)            */
  DISPH_FIELD_BALSARA = 15, /* S out     Balsara factor (1 when switch is off) */
  DISPH_FIELD_DIVV = 16,    /* S out     SPH velocity divergence               */
  DISPH_FIELD_CURLV = 17,   /* S out     |SPH velocity curl|                   */
  DISPH_FIELD_FLAGS = 18,   /* int32 in  bit 0 (DISPH_FLAG_FIXED): wall particle */
  DISPH_FIELD_Z = 19,       /* S in/out  the evolved weight of GDISPH (Z = (P +   */
                            /*           P_REF)^zeta dV) and DISPH_EOS (Y = (P +  */
                            /*           P_REF) dV), > 0, evolved by disph_step   */
                            /*           (set_field(U) rescales it by the u part  */
                            /*           of its kick); if never set, the first    */
                            /*           density pass makes it from the SSPH      */
                            /*           volume and EOS pressure: (P + P_REF)^zeta */
                            /*           m / rho (ideal gas, P_REF = 0: ((g-1) m  */
                            /*           u)^zeta (m/rho)^(1-zeta)).  Since 0.2    */
  DISPH_FIELD_GRADH_G = 20, /* S out     G_i of the pair grad-h factor            */
                            /*           f_ij = 1 - G_i / w_j of a number-density */
                            /*           h (Hopkins 2013; w the formulation's     */
                            /*           weight m, U or Z); 0 otherwise, where    */
                            /*           GRADH holds f_i.  Since 0.2              */
  DISPH_FIELD_MATERIAL = 21,/* int32 in  material id (0 .. DISPH_MAX_MATERIALS-1)  */
                            /*           selecting the EOS (disph_ctx_set_material); */
                            /*           0 by default.  Since 0.3                 */
  DISPH_FIELD_ALPHA = 22    /* S in/out  the switched viscosity alpha_i (with     */
                            /*           DISPH_PARAM_AV_SWITCH), evolved by       */
                            /*           disph_step.  Since 0.3                   */
};

enum disph_flag {
  DISPH_FLAG_FIXED = 1  /* neither moves nor changes u; still a neighbour       */
};

/* ---- Run statistics (disph_get_stat) ------------------------------------ */
enum disph_stat {
  DISPH_STAT_TIME = 0,        /* simulated time advanced by disph_step          */
  DISPH_STAT_STEPS = 1,       /* steps taken by disph_step                      */
  DISPH_STAT_LIB_SECONDS = 2, /* wall seconds spent inside compute/step calls   */
  DISPH_STAT_EKIN = 3,        /* sum 1/2 m v^2 of the current state             */
  DISPH_STAT_ETHERM = 4,      /* sum m u                                        */
  DISPH_STAT_MOM_X = 5,       /* sum m v                                        */
  DISPH_STAT_MOM_Y = 6,
  DISPH_STAT_MOM_Z = 7,
  DISPH_STAT_MASS = 8,        /* sum m                                          */
  DISPH_STAT_LAST_DT = 9,     /* time step of the last disph_step               */
  DISPH_STAT_N = 10,          /* number of particles                            */
  DISPH_STAT_H_ITER_MAX = 11, /* most h iterations any particle needed (last pass) */
  DISPH_STAT_EPOT_EXT = 12,   /* - sum m g.x (potential of the external field)  */
  DISPH_STAT_U_CLIPS = 13,    /* kicks whose u decrease was clipped (see disph_step) */
  DISPH_STAT_P_FLOORED = 14,  /* particles whose EOS pressure was raised to
                                 DISPH_PARAM_P_FLOOR in the last density pass  Since 0.3 */
  DISPH_STAT_E_CLIPPED = 15,  /* energy the clipped kicks added: sum m (u_kept - u_kick)
                                 over every clipped kick (U_FLOOR or u/2)  Since 0.3 */
  DISPH_STAT_SUBSTEPS = 16,   /* substeps of the last disph_step (1: global step)  Since 0.3 */
  DISPH_STAT_UPDATES = 17     /* particle updates (density + force + kick) of the last
                                 disph_step (n: global step)  Since 0.3 */
};

/* ---- Equations of state (disph_ctx_set_material) ------------------------ */
/* Each material has one EOS P(rho, u) and its parameters (SI or any        */
/* consistent units; the library converts nothing):                         */
/*   IDEAL       {gamma}            P = (gamma-1) rho u                       */
/*   ISOTHERMAL  {c}                P = c^2 rho (u is carried but unused)     */
/*   STIFFENED   {gamma, P_inf}     P = (gamma-1) rho u - gamma P_inf          */
/*   TILLOTSON   {rho0, a, b, A, B, u0, u_iv, u_cv, alpha, beta}  (Tillotson  */
/*               1962; Melosh 1989): condensed/cold for rho >= rho0 or        */
/*               u <= u_iv, expanded/hot for rho < rho0 and u >= u_cv,        */
/*               blended linearly in u between; c^2 floored at 0.01 A/rho0     */
/*   CALLBACK    a disph_eos_fn (disph_ctx_set_material_callback)             */
/* Material 0 is IDEAL with gamma = DISPH_PARAM_GAMMA until set otherwise.   */
/* SSPH, GDISPH and DISPH_EOS use any EOS; DISPH (zeta = 1, P = (g-1) q) is   */
/* the ideal-gas formulation and refuses other materials.                    */
/* Numbering (append-only): the built-in EOS are 0-3 and, from 0.4 on, 5 and  */
/* up; 4 is DISPH_EOS_CALLBACK, a special id that stays 4 and is never a      */
/* built-in (disph_eos_name gives NULL for an id that is neither).            */
enum disph_eos {
  DISPH_EOS_IDEAL = 0,
  DISPH_EOS_ISOTHERMAL = 1,
  DISPH_EOS_STIFFENED = 2,
  DISPH_EOS_TILLOTSON = 3,
  DISPH_EOS_CALLBACK = 4
};
#define DISPH_MAX_MATERIALS 64
#define DISPH_EOS_MAX_PARAMS 10

/* Standard Tillotson parameter sets, SI units (disph_tillotson_params). */
enum disph_tillotson_material {
  DISPH_TILLOTSON_GRANITE = 0,
  DISPH_TILLOTSON_BASALT = 1,
  DISPH_TILLOTSON_IRON = 2,
  DISPH_TILLOTSON_WATER_ICE = 3
};

/* A caller's EOS, evaluated in batches: for i < n, from rho[i] > 0 and u[i]
 * write P[i] and cs[i] >= 0 (the adiabatic sound speed, c^2 = dP/drho|_u +
 * P/rho^2 dP/du|_rho); dP_drho and dP_du (the partial derivatives) are NULL
 * unless the formulation needs them (GDISPH, DISPH_EOS).  Return 0, or
 * nonzero to stop the pass with DISPH_ERR_NONPHYSICAL.  Called from the
 * thread that called the library, once per material per density pass, with
 * the active particles of that material. */
typedef int (*disph_eos_fn)(void *user, size_t n, const double *rho, const double *u,
                            double *P, double *cs, double *dP_drho, double *dP_du);

typedef struct disph_ctx disph_ctx;

/* ---- Ghost particles and distributed runs (MPI)  Since 0.3 -------------- */
/* A context may hold, after its own (local) particles, read-only copies of  */
/* particles that another process owns: disph_ctx_set_nghost(ctx, g) makes   */
/* the last g particles of the caller's order ghosts.  Ghosts are neighbours */
/* in every pass but are never computed (never active), never kicked or      */
/* drifted, do not set the time step and are left out of every statistic    */
/* (MASS, EKIN, ..., N counts the local particles).  Their fields come from  */
/* their owners: disph_ghost_pack() copies the fields a ghost needs before   */
/* the density pass (DISPH_GHOST_DENSITY) or before the force pass           */
/* (DISPH_GHOST_FORCE: the density outputs and the solved h) for a list of   */
/* particles into one contiguous buffer of doubles, disph_ghost_unpack()     */
/* writes such a buffer into ghosts of another context.  DISPH_GHOST_STATE   */
/* is the whole per-particle state (inputs, every computed field and the     */
/* validity of the results), for moving particles between contexts          */
/* (migration) without losing the forces that open the next step.           */
enum disph_ghost_pass {
  DISPH_GHOST_DENSITY = 0,
  DISPH_GHOST_FORCE = 1,
  DISPH_GHOST_STATE = 2
};
/* disph_step calls an exchange function (disph_ctx_set_exchange) at fixed   */
/* points, always in this order and on every process alike, so that a       */
/* caller can keep its processes in step (e.g. with MPI collectives):       */
/*   DENSITY  before a density pass (only when the step's opening passes   */
/*            must be computed, and after the drift): refresh the ghosts'   */
/*            DISPH_GHOST_DENSITY fields (the owners' drifted, predicted    */
/*            state);                                                       */
/*   FORCE    after the density pass (and the viscosity switch update),    */
/*            before the force pass: refresh DISPH_GHOST_FORCE;             */
/*   DT       *value is this context's step (min over its local particles, */
/*            at most dt_max): lower it to the global minimum;              */
/*   END      the step is done on this context; returning nonzero undoes it */
/* `status` is this context's own result so far (DISPH_OK or an error      */
/* code); the function is called even after a local failure so that every  */
/* process reaches the same calls.  It returns 0 to continue or a nonzero   */
/* disph_status to stop the step (the state before the step is restored).  */
/* Inside it, only disph_ghost_pack/unpack, disph_get_stat and              */
/* disph_ctx_last_error may be called on ctx.                               */
enum disph_exchange_stage {
  DISPH_EXCHANGE_DENSITY = 0,
  DISPH_EXCHANGE_FORCE = 1,
  DISPH_EXCHANGE_DT = 2,
  DISPH_EXCHANGE_END = 3
};
typedef int (*disph_exchange_fn)(void *user, disph_ctx *ctx, int stage, int status,
                                 double *value);

/* ---- Versions ----------------------------------------------------------- */
/** disph_version_number() : DISPH_VERSION_NUMBER of the library actually loaded.  Since 0.1 */
DISPH_API unsigned disph_version_number(void);
/** disph_version_string() : "MAJOR.MINOR.PATCH", static storage.  Since 0.1 */
DISPH_API const char *disph_version_string(void);
/** disph_abi_version() : DISPH_ABI_VERSION of the library loaded; compare it
 *  with the macro your code was compiled against.  Since 0.1 */
DISPH_API int disph_abi_version(void);
/** disph_build_info() : compiler, flags and OpenMP state of this build, and
 *  ("simd portable", "avx2", "avx2+avx512f") the instruction set of the loops
 *  chosen for this CPU when the library was loaded (every choice gives the
 *  same bits), static storage.  Since 0.1 (simd: since 0.3) */
DISPH_API const char *disph_build_info(void);

/* ---- Status ------------------------------------------------------------- */
/** disph_status_string() : generic text for a return code ("unknown status"
 *  for others), static storage.  Since 0.1 */
DISPH_API const char *disph_status_string(int code);
/** disph_ctx_last_error() : the message of the last failed call on ctx, naming
 *  the offending particle index or parameter; "" after a success.  Valid until
 *  the next call on ctx.  Since 0.1 */
DISPH_API const char *disph_ctx_last_error(const disph_ctx *ctx);

/* ---- Context ------------------------------------------------------------ */
/** disph_ctx_create() : a new context with default parameters, or NULL if out
 *  of memory.  Since 0.1 */
DISPH_API disph_ctx *disph_ctx_create(void);
/** disph_ctx_free() : releases ctx and everything it holds.  NULL is a no-op.
 *  Since 0.1 */
DISPH_API void disph_ctx_free(disph_ctx *ctx);

/* ---- Parameters --------------------------------------------------------- */
/** disph_ctx_set_param() : set parameter `param` (enum disph_param).
 *  Returns DISPH_ERR_PARAM for an unknown id or a value outside
 *  disph_param_bounds() (or not whole for an integer parameter); the old value
 *  is kept.  A change invalidates what depends on it (reading it gives
 *  DISPH_ERR_STATE until recomputed; disph_param_invalidates() gives it per
 *  parameter since 0.4): CFL, AV_ALPHA, AV_BETA and EXT_ACC_*
 *  invalidate the force-pass fields; C_FORCE, C_ENERGY, U_FLOOR, NUM_THREADS,
 *  AV_ALPHA_MIN/MAX, AV_DECAY, DT_MIN, DT_STALL, TIMESTEPS and
 *  TIMESTEP_LIMITER invalidate nothing; every other parameter invalidates the
 *  density and force fields.  ZETA and P_REF also discard Z (the next pass
 *  starts it again), as does switching to or from DISPH_EOS; AV_SWITCH
 *  restarts alpha.  Changing DIM, the box or periodicity requires
 *  disph_set_particles() again.  Since 0.1 */
DISPH_API int disph_ctx_set_param(disph_ctx *ctx, int param, double value);
/** disph_ctx_get_param() : current value into *value.  Since 0.1 */
DISPH_API int disph_ctx_get_param(const disph_ctx *ctx, int param, double *value);
/** disph_param_bounds() : closed range [*lo, *hi] of valid values and whether
 *  the parameter is integer-valued (*is_integer may be NULL).  Since 0.1 */
DISPH_API int disph_param_bounds(int param, double *lo, double *hi, int *is_integer);
/** disph_param_name() : "gamma", "av_alpha", ...; NULL for an unknown id.
 *  Since 0.1 */
DISPH_API const char *disph_param_name(int param);
/** disph_param_default() : the default value into *value.  Since 0.1 */
DISPH_API int disph_param_default(int param, double *value);
/** disph_scheme_name(), disph_kernel_name(), disph_field_name() : short
 *  lowercase names ("disph", "wendland_c4", "acc"); NULL if unknown.  Since 0.1 */
DISPH_API const char *disph_scheme_name(int scheme);
DISPH_API const char *disph_kernel_name(int kernel);
DISPH_API const char *disph_field_name(int field);
/** disph_field_components() : 3 for vector fields, 1 for scalars, 0 if the
 *  field is unknown.  Since 0.1 */
DISPH_API int disph_field_components(int field);

/* ---- Particles (the plan) ----------------------------------------------- */
/** disph_set_particles() : copy n particles into ctx and build the linked
 *  cells for their positions.
 *    pos  (n,3)  positions; on periodic axes inside [BOX_MIN, BOX_MAX)
 *    vel  (n,3)  velocities, or NULL for all zero
 *    mass (n)    masses > 0
 *    u    (n)    specific internal energies > 0
 *    h    (n)    smoothing lengths > 0, the starting guess for the h solve
 *  Every value must be finite.  Returns DISPH_ERR_INVALID_ARG naming the first
 *  offending particle and field; ctx then keeps its previous particles.
 *  Flags and material ids are reset to 0, the active list to "all", Z and
 *  alpha to "not set", and the run clock, statistics and the stall
 *  detector's reference to zero; parameters and materials are kept.  Since 0.1 */
DISPH_API int disph_set_particles(disph_ctx *ctx, size_t n, const double *pos,
                                  const double *vel, const double *mass,
                                  const double *u, const double *h);
/** disph_set_field() : overwrite one per-particle double field (n values, or
 *  (n,3) for vectors) for the particles already set.  Accepts POS (rebuilds
 *  the cells), VEL, MASS, U, H, and the density-pass outputs RHO, Q, P, CS,
 *  GRADH, GRADH_G, BALSARA for particles outside the active list (read-only ghosts or
 *  inactive particles whose density the caller keeps; without an active list
 *  these are DISPH_ERR_STATE).  H changed for inactive particles only (a
 *  ghost's solved h, between its owner's density pass and the force pass)
 *  keeps the active particles' density pass valid.  Same checks as disph_set_particles().  If
 *  rebuilding the cells for new positions runs out of memory, the previous
 *  positions are kept and the next compute call rebuilds the cells.  Since 0.1 */
DISPH_API int disph_set_field(disph_ctx *ctx, int field, size_t n, const double *data);
/** disph_set_field_i32() : an int32 field (DISPH_FIELD_FLAGS, since 0.3 also
 *  DISPH_FIELD_MATERIAL: ids in [0, DISPH_MAX_MATERIALS)).  Since 0.1 */
DISPH_API int disph_set_field_i32(disph_ctx *ctx, int field, size_t n, const int32_t *data);
/** disph_get_field_i32() : copy an int32 field (FLAGS, MATERIAL) into out, in
 *  the caller's order.  Since 0.3 */
DISPH_API int disph_get_field_i32(const disph_ctx *ctx, int field, size_t n, int32_t *out);

/* ---- Materials and equations of state ----------------------------------- */
/** disph_ctx_set_material() : material id `material` (0 .. DISPH_MAX_MATERIALS-1)
 *  gets EOS `eos` (enum disph_eos, not CALLBACK) with its nparams =
 *  disph_eos_nparams(eos) parameters (checked: DISPH_ERR_PARAM names the bad
 *  one).  Invalidates the density and force fields.  Since 0.3 */
DISPH_API int disph_ctx_set_material(disph_ctx *ctx, int material, int eos, const double *params,
                                     int nparams);
/** disph_ctx_set_material_callback() : material id `material` gets the
 *  caller's EOS fn, called with `user` (see disph_eos_fn).  Since 0.3 */
DISPH_API int disph_ctx_set_material_callback(disph_ctx *ctx, int material, disph_eos_fn fn,
                                              void *user);
/** disph_ctx_get_material() : the EOS of a material into *eos and its
 *  parameters into params (room for DISPH_EOS_MAX_PARAMS; may be NULL), their
 *  number into *nparams (may be NULL).  Since 0.3 */
DISPH_API int disph_ctx_get_material(const disph_ctx *ctx, int material, int *eos,
                                     double *params, int *nparams);
/** disph_eos_nparams(), disph_eos_name() : parameter count (-1 if unknown) and
 *  short name ("ideal", "isothermal", "stiffened", "tillotson", "callback"). Since 0.3 */
DISPH_API int disph_eos_nparams(int eos);
DISPH_API const char *disph_eos_name(int eos);
/** disph_tillotson_params() : the 10 Tillotson parameters of a standard
 *  material (enum disph_tillotson_material) in SI units into params; its
 *  name ("granite", ...) into *name (may be NULL).  Since 0.3 */
DISPH_API int disph_tillotson_params(int material, double *params, const char **name);
/** disph_scheme_ghost_fields() : the fields a read-only ghost particle (one
 *  outside the active list whose values the caller supplies, e.g. from
 *  another MPI rank) needs for formulation `scheme` before the density pass
 *  (pass 0) or before the force pass (pass 1: the density outputs; the
 *  ghost's h solved by its owner's density pass also goes with them, which
 *  set_field(H) allows without invalidating the active particles' density).  Up to
 *  max ids go to fields (may be NULL); returns their number, or -1 for an
 *  unknown scheme or pass.  Since 0.3 */
DISPH_API int disph_scheme_ghost_fields(int scheme, int pass, int *fields, int max);
/** disph_eos_eval() : the EOS of a material of ctx at n states: P, cs, and
 *  optionally (non-NULL) dP/drho, dP/du; no floor is applied.  A non-finite
 *  answer (e.g. u near DBL_MAX) is DISPH_ERR_NONPHYSICAL naming the state;
 *  a built-in EOS then writes nothing (a callback has written its own
 *  answers).  Since 0.3 */
DISPH_API int disph_eos_eval(disph_ctx *ctx, int material, size_t n, const double *rho,
                             const double *u, double *P, double *cs, double *dP_drho,
                             double *dP_du);
/** disph_set_active() : compute only for the nactive particles listed (indices
 *  into the caller's order, each < n, no duplicates); all particles remain
 *  neighbours.  nactive = 0 (idx may be NULL) means all.  Since 0.1 */
DISPH_API int disph_set_active(disph_ctx *ctx, size_t nactive, const size_t *idx);

/* ---- Compute (the execute) ---------------------------------------------- */
/** disph_compute_density() : for every active particle, solve the smoothing
 *  length (Newton-Raphson with a bisection fallback to DISPH_PARAM_H_TOL) and
 *  compute rho, q, P, c_s, the grad-h factor, neighbour count and (with the
 *  Balsara switch or a viscosity switch) div v, curl v.  DISPH_ERR_NOT_CONVERGED names the particle;
 *  h is then left as it was, and the density and force fields are not valid
 *  (DISPH_ERR_STATE) until a pass succeeds.  Since 0.1 */
DISPH_API int disph_compute_density(disph_ctx *ctx);
/** disph_compute_forces() : acceleration, du/dt, signal velocity and Courant
 *  step of every active particle, from the last density pass (DISPH_ERR_STATE
 *  if there is none for the current particles and parameters).  The pass
 *  writes its fields in place: if it fails once running, ACC, DUDT, VSIG and
 *  DT are not valid (DISPH_ERR_STATE) until a pass succeeds.  Since 0.1 */
DISPH_API int disph_compute_forces(disph_ctx *ctx);
/** disph_get_field() : copy a field into out (n values, or (n,3)), in the
 *  caller's order.  Output fields not yet computed give DISPH_ERR_STATE.  With
 *  an active list, only the active entries of out are written.  Like every
 *  function taking a const disph_ctx *, it leaves the particles and results
 *  untouched but records its error message (disph_ctx_last_error): the
 *  message buffer is the one mutable part of a const context, so one context
 *  still must not be used by two threads at once.  Since 0.1 */
DISPH_API int disph_get_field(const disph_ctx *ctx, int field, size_t n, double *out);

/* ---- Time integration --------------------------------------------------- */
/** disph_step() : one kick-drift-kick leapfrog step of all non-fixed particles
 *  with a global time step
 *      dt = min(dt_max, min_i CFL 2h_i/vsig_i, C_FORCE sqrt(2h_i/|a_i|),
 *               C_ENERGY u_i/|du_i/dt| where du_i/dt < 0 and u_i is above
 *               U_FLOOR).
 *  Computes density and forces first if they are not current.  The time step
 *  taken goes to *dt_taken (may be NULL).  u stays positive: the C_ENERGY
 *  limit bounds the decrease per step, and a kick never lowers u below
 *  max(U_FLOOR, u/2) (such clipped kicks are counted in DISPH_STAT_U_CLIPS,
 *  the energy they add in DISPH_STAT_E_CLIPPED); a particle held at U_FLOOR
 *  does not limit the step.  A step below DT_MIN, or below DT_STALL times the
 *  largest step of the run, is DISPH_ERR_NONPHYSICAL naming the particle that
 *  set it, the criterion, and its neighbours (count, nearest distance, range
 *  of u): a collapsing u or coinciding particles stop with a cause instead of
 *  stalling (a step that dt_max sets, with either DISPH_PARAM_TIMESTEPS, is
 *  not a stall).  Every pass checks its outputs: a NaN or infinite value is
 *  DISPH_ERR_NONPHYSICAL naming the particle and the quantity.
 *  After a step, the density- and force-pass fields (RHO, Q, P, ACC, DUDT, ...)
 *  are those evaluated at x^{n+1} with the predicted v* = v^n + a^n dt and
 *  u* = u^n + (du/dt)^n dt (GADGET-style predictor); they open the next step.
 *  A new context started from the stepped (x, v, u) recomputes them at the
 *  corrected v, u, which differ at O(dt).
 *  On failure the state is that before the step.  Since 0.1 */
DISPH_API int disph_step(disph_ctx *ctx, double dt_max, double *dt_taken);
/** disph_get_stat() : a run statistic (enum disph_stat) into *value.  A sum
 *  that overflows the double range (EKIN with |v| ~ 1e154, ETHERM with
 *  m u ~ 1e308, ...) is DISPH_ERR_NONPHYSICAL and leaves *value.  Since 0.1 */
/** disph_set_stat() : set TIME, STEPS or LAST_DT (a restart continues the
 *  clock of the run it restarts from); other statistics are
 *  DISPH_ERR_INVALID_ARG.  Since 0.3 */
DISPH_API int disph_set_stat(disph_ctx *ctx, int stat, double value);
DISPH_API int disph_get_stat(const disph_ctx *ctx, int stat, double *value);

/* ---- Kernels and interpolation ------------------------------------------- */
/** disph_kernel_values() : W(r_i, h_i) and dW/dr at n separations r (>= 0)
 *  and smoothing lengths h (> 0, support 2h) for kernel and dim, with the
 *  library's normalisation; dwdr may be NULL.  Since 0.3 */
DISPH_API int disph_kernel_values(int kernel, int dim, size_t n, const double *r, const double *h,
                                  double *w, double *dwdr);
/** disph_kernel_default_ngb() : the neighbour number DISPH_PARAM_NGB = 0
 *  stands for (within 2h); 0 for an unknown kernel or dim.  Since 0.3 */
DISPH_API double disph_kernel_default_ngb(int kernel, int dim);
/** disph_interpolate() : SPH estimates at npts points x ((npts,3)) from the
 *  context's particles (positions, h, periodic images; scatter form, each
 *  particle with its own h): den[p] = sum_j vol_j W(|x_p - x_j|, h_j) and, for
 *  nf quantities values ((n, nf) row-major, caller order),
 *  out[p nf + f] = sum_j vol_j values[j nf + f] W(...).  out/den give the
 *  Shepard-normalised interpolant out/den; vol is e.g. m/rho (caller order).
 *  Bitwise identical for any thread count.  Since 0.3 */
DISPH_API int disph_interpolate(disph_ctx *ctx, size_t npts, const double *x, const double *vol,
                                int nf, const double *values, double *out, double *den);

/* ---- Checkpoints (exact restarts) ---------------------------------------- */
/** disph_checkpoint_size() : bytes disph_checkpoint_save() needs for the
 *  current state (0 for NULL).  Since 0.3 */
DISPH_API size_t disph_checkpoint_size(const disph_ctx *ctx);
/** disph_checkpoint_save() : the whole state -- parameters, materials (not
 *  callbacks), every per-particle array including the computed fields and
 *  the internal particle order, the run clock and statistics -- into buf
 *  (size >= disph_checkpoint_size()).  A context loaded from it continues
 *  bitwise as this one would have.  Native byte order: a checkpoint is for
 *  restarting with a library of the same ABI, not an archive.  Since 0.3 */
DISPH_API int disph_checkpoint_save(const disph_ctx *ctx, void *buf, size_t size);
/** disph_checkpoint_load() : replace ctx's state by a saved one (checked:
 *  magic, ABI, field table and parameter counts, sizes, the order being a
 *  permutation); on failure ctx is unchanged.  Materials that were callbacks
 *  come back undefined: set them again.  Since 0.3 */
DISPH_API int disph_checkpoint_load(disph_ctx *ctx, const void *buf, size_t size);

/* ---- Ghosts (see "Ghost particles and distributed runs" above) ---------- */
/** disph_ctx_set_nghost() : the last nghost particles (caller order
 *  [n - nghost, n)) are ghosts from now on (0: none); at least one particle
 *  must stay local.  Replaces the active list (the locals are active) and
 *  invalidates the results.  disph_set_particles() resets it to 0; a
 *  checkpoint does not keep it (a loaded context holds the ghosts as
 *  inactive particles: set the count again).  With
 *  ghosts, disph_step needs DISPH_TIMESTEPS_GLOBAL (individual time steps
 *  across processes would need an exchange per substep: DISPH_ERR_UNSUPPORTED).
 *  Since 0.3 */
DISPH_API int disph_ctx_set_nghost(disph_ctx *ctx, size_t nghost);
/** disph_ghost_fields() : the fields in a DISPH_GHOST_DENSITY (pass 0) or
 *  DISPH_GHOST_FORCE (pass 1) record of ctx, in record order: the
 *  formulation's list (disph_scheme_ghost_fields) and, with a viscosity
 *  switch, DIVV (pass 0: the neighbours' div v of the last pass) and ALPHA
 *  (pass 1: after the switch update).  Up to max ids to fields (may be
 *  NULL); returns their number, -1 for another pass.  Since 0.3 */
DISPH_API int disph_ghost_fields(const disph_ctx *ctx, int pass, int *fields, int max);
/** disph_ghost_record_size() : doubles per particle of a record of `pass`
 *  (enum disph_ghost_pass) for ctx's current parameters (vectors take 3,
 *  MATERIAL one, exactly), or -1.  Records of two contexts are compatible
 *  when their parameters are equal.  Since 0.3 */
DISPH_API int disph_ghost_record_size(const disph_ctx *ctx, int pass);
/** disph_ghost_pack() : for the nidx particles idx (caller order, any
 *  particles of ctx) write their records of `pass` one after another into
 *  buf (nidx * disph_ghost_record_size() doubles).  DISPH_GHOST_FORCE needs
 *  a current density pass (DISPH_ERR_STATE otherwise); DISPH_GHOST_STATE
 *  records note which results are current.  Since 0.3 */
DISPH_API int disph_ghost_pack(const disph_ctx *ctx, int pass, size_t nidx, const size_t *idx,
                               double *buf);
/** disph_ghost_unpack() : write records made by disph_ghost_pack() of a
 *  context with the same parameters.  DENSITY and FORCE: into the listed
 *  particles, which must be ghosts (DISPH_ERR_INVALID_ARG otherwise); DENSITY
 *  invalidates the results (outside an exchange), FORCE keeps the locals'
 *  density pass.  STATE: nidx must be n (every particle, each once); the
 *  whole state is replaced and the results are current if they were for
 *  every record (the caller vouches that the records come from contexts
 *  with ctx's parameters).  Values are checked like disph_set_field (and
 *  NaN/inf anywhere; a STATE record's results by their rules only where
 *  its validity word says they are current); on failure nothing is written
 *  (a STATE unpack that runs out of memory rebuilding the cells has written
 *  the records and leaves the results stale).  Since 0.3 */
DISPH_API int disph_ghost_unpack(disph_ctx *ctx, int pass, size_t nidx, const size_t *idx,
                                 const double *buf);
/** disph_ghost_record_offset() : where field `field` starts inside a record
 *  of `pass` for ctx (in doubles; STATE records start with their validity
 *  word, bit 0 density, bit 1 forces, bit 2 Z, bit 3 alpha current), or -1
 *  if the record does not hold it.  Since 0.3 */
DISPH_API int disph_ghost_record_offset(const disph_ctx *ctx, int pass, int field);
/** disph_ctx_set_exchange() : the function disph_step calls at its exchange
 *  points (enum disph_exchange_stage), with user; NULL for none (the
 *  default).  Kept by disph_set_particles and disph_checkpoint_load.
 *  Since 0.3 */
DISPH_API int disph_ctx_set_exchange(disph_ctx *ctx, disph_exchange_fn fn, void *user);

/* ---- Metadata: fields, parameters, equations of state  Since 0.4 -------- */
/* The library's own tables answer these queries, so that a binding, a      */
/* snapshot writer or a manual need not copy them.  They take no context    */
/* (thread-safe).                                                           */
/*                                                                          */
/* Units are dimension strings (the library converts nothing): the factors  */
/* M (mass), L (length) and T (time) in that order, each present only with  */
/* a nonzero integer exponent e, written "X" for e = 1 and "X^e" otherwise, */
/* separated by one space: velocity "L T^-1", pressure "M L^-1 T^-2"; "1"   */
/* for a dimensionless field, "" for one whose dimension depends on the     */
/* configuration (Z: pressure^zeta L^3, zeta = 1 for DISPH_EOS; GRADH_G:    */
/* the formulation's weight, m, m u or Z).                                  */
enum disph_field_bit {            /* disph_field_flags()                     */
  DISPH_FIELD_BIT_OUTPUT = 1,     /* written to snapshots (it has a snapshot name) */
  DISPH_FIELD_BIT_INT32 = 2,      /* int32 (disph_get_field_i32), else double */
  DISPH_FIELD_BIT_VECTOR = 4,     /* (n,3), else (n)                         */
  DISPH_FIELD_BIT_SETTABLE = 8,   /* disph_set_field / _i32 accept it (a      */
                                  /* density-pass output for inactive         */
                                  /* particles only)                          */
  DISPH_FIELD_BIT_DENSITY = 16,   /* made by the density pass                 */
  DISPH_FIELD_BIT_FORCE = 32      /* made by the force pass (neither: state)  */
};
/* What a change makes stale (disph_param_invalidates); bits 0-3 are also   */
/* those of the validity word of a DISPH_GHOST_STATE record.                */
enum disph_stale {
  DISPH_STALE_DENSITY = 1,   /* the density-pass fields (DISPH_ERR_STATE until computed) */
  DISPH_STALE_FORCES = 2,    /* the force-pass fields                                  */
  DISPH_STALE_Z = 4,         /* Z: the next density pass starts it again               */
  DISPH_STALE_ALPHA = 8,     /* alpha: starts again (AV_ALPHA, or AV_ALPHA_MIN)        */
  DISPH_STALE_PARTICLES = 16 /* the compute calls give DISPH_ERR_STATE until           */
                             /* disph_set_particles() (DIM, the periodicity of an axis */
                             /* in use, the box of a periodic one)                     */
};
/** disph_field_units() : the dimension string of a field (see above); NULL
 *  for an unknown id.  Since 0.4 */
DISPH_API const char *disph_field_units(int field);
/** disph_field_description() : one line on what the field holds, for
 *  snapshot attributes and manuals; NULL for an unknown id.  Since 0.4 */
DISPH_API const char *disph_field_description(int field);
/** disph_field_snapshot_name() : the dataset name of the field in a
 *  SWIFT-layout snapshot ("Coordinates", "Velocities", "Masses",
 *  "InternalEnergies", "Densities", ...; the library's own fields
 *  "DisphSmoothingLengths" (h, support 2h: SWIFT's "SmoothingLengths" is
 *  2h / gamma_K, which a writer derives), "ViscosityParameters",
 *  "MaterialIDs", ...), unique among the fields; NULL for an unknown id or
 *  a field not written to snapshots.  Since 0.4 */
DISPH_API const char *disph_field_snapshot_name(int field);
/** disph_field_flags() : the enum disph_field_bit bits of a field, -1 for an
 *  unknown id.  Since 0.4 */
DISPH_API int disph_field_flags(int field);
/** disph_param_invalidates() : the enum disph_stale bits of what a change
 *  of parameter `param` makes stale (disph_ctx_set_param; DENSITY always
 *  with FORCES), 0 for none, -1 for an unknown id.  SCHEME gives Z for a
 *  switch to or from DISPH_EOS only (Z holds another quantity there).
 *  Since 0.4 */
DISPH_API int disph_param_invalidates(int param);
/** disph_eos_param_name() : the name of parameter k (0 .. nparams - 1) of
 *  EOS `eos` (enum disph_eos), in the order disph_ctx_set_material takes
 *  them: IDEAL "gamma"; ISOTHERMAL "cs"; STIFFENED "gamma", "p_inf";
 *  TILLOTSON "rho0", "a", "b", "A", "B", "u0", "u_iv", "u_cv", "alpha",
 *  "beta" (case matters); NULL for an unknown eos or k (CALLBACK has no
 *  parameters).  Since 0.4 */
DISPH_API const char *disph_eos_param_name(int eos, int k);

/* ---- Formulation information  Since 0.4 -------------------------------- */
/* What each formulation (enum disph_scheme) is and needs, for callers that  */
/* choose behaviour by formulation (bindings, drivers, snapshot writers)     */
/* without testing its name.  The ids are 0 .. disph_scheme_count() - 1.    */
/* disph_scheme_flags() bits (values pinned, append-only):                  */
enum disph_scheme_flag {
  DISPH_SCHEME_FLAG_TAKES_EOS = 1,       /* P and c_s from each particle's material
                                            (disph_ctx_set_material): any EOS      */
  DISPH_SCHEME_FLAG_IDEAL_GAS_ONLY = 2,  /* every material must be the ideal gas of
                                            DISPH_PARAM_GAMMA (the density pass
                                            refuses others: DISPH_ERR_UNSUPPORTED) */
  DISPH_SCHEME_FLAG_EVOLVED_WEIGHT = 4,  /* a volume weight in DISPH_FIELD_Z that
                                            disph_step evolves (a state field: ghosts,
                                            checkpoints and restarts carry it)     */
  DISPH_SCHEME_FLAG_EOS_DERIVATIVES = 8, /* asks the EOS for dP/drho and dP/du (a
                                            callback gets them non-NULL)           */
  DISPH_SCHEME_FLAG_USES_ZETA = 16,      /* reads DISPH_PARAM_ZETA                */
  DISPH_SCHEME_FLAG_USES_P_REF = 32      /* reads DISPH_PARAM_P_REF (P + P_REF must
                                            stay > 0)                              */
};
/* What disph_scheme_query() answers (values pinned, append-only):           */
enum disph_scheme_info {
  DISPH_SCHEME_INFO_ZETA = 1,         /* the exponent zeta of (P + P_REF)^zeta dV that
                                         the formulation fixes: 1 for DISPH and
                                         DISPH_EOS; -1 where it fixes none (GDISPH,
                                         which reads DISPH_PARAM_ZETA, and SSPH,
                                         which has no pressure-weighted volume)   */
  DISPH_SCHEME_INFO_PRESET_OF = 2,    /* the formulation this one is a parameter
                                         preset of (DISPH_EOS: GDISPH), -1 for a
                                         formulation of its own                   */
  DISPH_SCHEME_INFO_PRESET_PARAM = 3, /* the parameter (enum disph_param) a preset
                                         fixes (DISPH_EOS: DISPH_PARAM_ZETA), -1
                                         for a formulation of its own             */
  DISPH_SCHEME_INFO_PRESET_VALUE = 4  /* the value it fixes it at (DISPH_EOS: 1), 0
                                         for a formulation of its own             */
};
/** disph_scheme_count() : the number of formulations of the library loaded;
 *  their ids (enum disph_scheme) are 0 .. count - 1.  Since 0.4 */
DISPH_API int disph_scheme_count(void);
/** disph_scheme_flags() : the enum disph_scheme_flag bits of formulation
 *  `scheme`, or -1 for an unknown id.  Since 0.4 */
DISPH_API int disph_scheme_flags(int scheme);
/** disph_scheme_query() : item `what` (enum disph_scheme_info) of
 *  formulation `scheme` into *value.  DISPH_ERR_PARAM for an unknown scheme
 *  or item, DISPH_ERR_INVALID_ARG for value NULL (*value then untouched).
 *  Since 0.4 */
DISPH_API int disph_scheme_query(int scheme, int what, double *value);
/** disph_scheme_evolved_fields() : the fields disph_step integrates in time
 *  for formulation `scheme` (POS, VEL, U, and Z where it evolves a weight;
 *  ALPHA too, for every formulation, with a viscosity switch).  Up to max
 *  ids go to fields (may be NULL); returns their number, or -1 for an
 *  unknown scheme.  Since 0.4 */
DISPH_API int disph_scheme_evolved_fields(int scheme, int *fields, int max);
/** disph_scheme_description() : one line naming formulation `scheme` and
 *  its reference ("Density-independent SPH (Saitoh & Makino 2013)"), static
 *  storage; NULL for an unknown id.  Since 0.4 */
DISPH_API const char *disph_scheme_description(int scheme);

/* DISPH_CDEF_END */

#ifdef __cplusplus
}
#endif

#endif /* DISPH_H */
