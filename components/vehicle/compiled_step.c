/* The vehicle's communication step in C: the RK4 sub-steps of dynamics.py and the air data,
 * aerodynamics, thrust and mass properties at the end of the step that its outputs read.
 *
 * Why: a Python derivative evaluation costs about 90 us, and the vehicle's step was two fifths of a
 * co-simulation step through the FMUs (docs/performance.md). The Python model stays the model of
 * record; this file repeats its arithmetic operation for operation, in the same order, so the two
 * agree to the last bit (tests/components/vehicle/test_compiled_step.py holds them to that).
 * Where Python writes `x ** 2` this calls pow(), as CPython does: glibc's pow(x, 2.0) is not
 * always x * x. The build turns off floating-point contraction (no fused multiply-add) and gcc's
 * pow built-in for the same reason.
 *
 * Built by setup.py as components.vehicle._compiled_step with Python's limited API (one binary for
 * every Python from 3.11); the tables and constants come from compiled_step.py in one flat array.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.141592653589793 /* math.pi */
#endif

#ifndef SOURCE_SHA256
#define SOURCE_SHA256 ""
#endif

enum { NX = 17, RX = 0, RY, RZ, VX, VY, VZ, Q1, Q2, Q3, Q4, WP, WQ, WR, DY, DZ, DYD, DZD };
enum { N_COEF = 8, N_MASS_COLS = 9 };
/* what step() writes to `out`, the environment at the end of the step (compiled_step.OUT_NAMES) */
enum { O_H, O_LAT, O_VM, O_MACH, O_QBAR, O_ALPHA, O_BETA, O_COEF, O_THRUST = O_COEF + N_COEF, O_MASS, O_CG,
       O_IXX = O_CG + 3, O_IYY, O_IZZ, N_OUT };

/* the scalar parameters, in the order compiled_step.py packs them (PARAMETER_NAMES) */
enum {
    P_MU, P_RE, P_RP, P_RE2, P_RP2, P_J2, P_J3, P_J4, P_OMEGA, P_FLAT_FACTOR,
    P_S_REF, P_B_REF, P_X_A, P_X_G,
    P_EXIT_AREA, P_BURNOUT, P_THRUST_SCALE, P_TOTAL_PROPELLANT,
    P_M0, P_INERTIA_SCALE, P_CG_SHIFT,
    P_ATM_X0, P_ATM_DX,
    P_ACT_ORDER, P_ACT_LIMIT, P_ACT_RATE_LIMIT, P_ACT_TAU, P_ACT_WN, P_ACT_ZETA,
    P_W_PEAK, P_W_PEAK_ALT, P_W_SHEAR, P_W_DECAY, P_W_SURFACE, P_W_FROM_AZ, P_W_GUST, P_W_GUST_ALT, P_W_GUST_THICK,
    P_COEF_SCALE, /* eight: the factor on each aerodynamic coefficient, 1 where none */
    N_PARAM = P_COEF_SCALE + N_COEF
};

typedef struct {
    int n;          /* points */
    int hint;       /* the last bracket: lookups along a trajectory fall in the same or the next one */
    const double *x;
    const double *y; /* n values per column, columns one after another */
} Table;

typedef struct {
    double p[N_PARAM];
    Table vac_thrust, mass_flow, mass, aero, base_force;
    const double *cum;                 /* propellant consumed at each mass-flow time */
    int atm_n;
    const double *atm_log_rho, *atm_log_p, *atm_a;
    double *storage;
} Core;

typedef struct {
    double mass, cg[3], inertia[9], inertia_inv[9];
    double h, lat, c[9], vm, mach, qbar, alpha, beta, coef[N_COEF];
    double f_aero[3], m_aero[3], thrust, lever_g[3], g[3];
} Env;

/* ------------------------------------------------------------------ tables (common/tables.py) */

static int bracket(Table *t, double xq) {
    const double *x = t->x;
    int i = t->hint;
    if (x[i] <= xq && xq < x[i + 1]) return i;
    if (i + 2 <= t->n - 1 && x[i + 1] <= xq && xq < x[i + 2]) return t->hint = i + 1;
    int lo = 0, hi = t->n - 1; /* x[lo] <= xq < x[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= xq) lo = mid; else hi = mid;
    }
    return t->hint = lo;
}

/* Table1D: y0 + (y1 - y0) * (xq - x0) / (x1 - x0), clamped */
static double table1d(Table *t, double xq) {
    const double *x = t->x, *y = t->y;
    if (isnan(xq)) return NAN;
    if (xq <= x[0]) return y[0];
    if (xq >= x[t->n - 1]) return y[t->n - 1];
    int i = bracket(t, xq);
    double x0 = x[i], y0 = y[i];
    return y0 + (y[i + 1] - y0) * (xq - x0) / (x[i + 1] - x0);
}

/* MultiTable: one weight for every column */
static void multitable(Table *t, int ncols, double xq, double *out) {
    const double *x = t->x;
    int n = t->n;
    if (isnan(xq)) { for (int k = 0; k < ncols; k++) out[k] = NAN; return; }
    if (xq <= x[0]) { for (int k = 0; k < ncols; k++) out[k] = t->y[k * n]; return; }
    if (xq >= x[n - 1]) { for (int k = 0; k < ncols; k++) out[k] = t->y[k * n + n - 1]; return; }
    int i = bracket(t, xq);
    double w = (xq - x[i]) / (x[i + 1] - x[i]);
    for (int k = 0; k < ncols; k++) {
        const double *c = t->y + k * n;
        out[k] = c[i] + (c[i + 1] - c[i]) * w;
    }
}

/* ------------------------------------------------------------- the environment (dynamics.py) */

static double propellant_consumed(Core *c, double t) {
    Table *tab = &c->mass_flow;
    const double *x = tab->x;
    if (isnan(t)) return NAN;
    if (t <= x[0]) return 0.0;
    if (t >= x[tab->n - 1]) return c->p[P_TOTAL_PROPELLANT];
    int i = bracket(tab, t);
    double dt = t - x[i];
    double y0 = tab->y[i];
    double slope = (tab->y[i + 1] - y0) / (x[i + 1] - x[i]);
    return c->cum[i] + y0 * dt + 0.5 * slope * dt * dt;
}

static void mass_properties(Core *c, double consumed, Env *e) {
    double v[N_MASS_COLS];
    multitable(&c->mass, N_MASS_COLS, consumed, v);
    double s = c->p[P_INERTIA_SCALE];
    double ixx = s * v[3], iyy = s * v[4], izz = s * v[5], ixy = s * v[6], ixz = s * v[7], iyz = s * v[8];
    double rows[9] = {ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz};
    double a = iyy * izz - iyz * iyz, b = ixz * iyz - ixy * izz, cc = ixy * iyz - ixz * iyy;
    double det = ixx * a + ixy * b + ixz * cc;
    double d = ixx * izz - ixz * ixz, f = ixy * ixz - ixx * iyz, g = ixx * iyy - ixy * ixy;
    double inv[9] = {a / det, b / det, cc / det, b / det, d / det, f / det, cc / det, f / det, g / det};
    memcpy(e->inertia, rows, sizeof rows);
    memcpy(e->inertia_inv, inv, sizeof inv);
    e->mass = c->p[P_M0] - consumed;
    e->cg[0] = v[0] + c->p[P_CG_SHIFT];
    e->cg[1] = v[1];
    e->cg[2] = v[2];
}

static void geodetic_altitude(const Core *c, double x, double y, double z, double *h, double *lat) {
    const double *p = c->p;
    double rxy = sqrt(x * x + y * y);
    double phi = atan2(z, rxy);
    double big_phi = atan(tan(phi) / p[P_FLAT_FACTOR]);
    double cp = cos(big_phi), sp = sin(big_phi);
    double a = pow(cp / p[P_RE], 2.0) + pow(sp / p[P_RP], 2.0);
    double b = -rxy * cp / p[P_RE2] - z * sp / p[P_RP2];
    double cc = pow(z / p[P_RP], 2.0) + rxy * rxy / p[P_RE2] - 1.0;
    double ba = b / a;
    *h = -ba - sqrt(ba * ba - cc / a);
    *lat = big_phi;
}

static void atmosphere(const Core *c, double h, double *rho, double *pr, double *a) {
    double u = (h - c->p[P_ATM_X0]) / c->p[P_ATM_DX];
    int i;
    double w;
    if (isnan(u)) { *rho = *pr = *a = NAN; return; }
    if (u <= 0.0) { i = 0; w = 0.0; }
    else if (u >= (double)(c->atm_n - 1)) { i = c->atm_n - 2; w = 1.0; } /* int(u) >= n - 1 */
    else { i = (int)u; w = u - (double)i; }
    *rho = exp(c->atm_log_rho[i] + (c->atm_log_rho[i + 1] - c->atm_log_rho[i]) * w);
    *pr = exp(c->atm_log_p[i] + (c->atm_log_p[i + 1] - c->atm_log_p[i]) * w);
    *a = c->atm_a[i] + (c->atm_a[i + 1] - c->atm_a[i]) * w;
}

static double wind_speed(const double *p, double h) {
    double peak = p[P_W_PEAK], surface = p[P_W_SURFACE], gust = p[P_W_GUST];
    double peak_alt = p[P_W_PEAK_ALT], shear = p[P_W_SHEAR], decay = p[P_W_DECAY];
    double v;
    if (peak == 0.0 && surface == 0.0 && gust == 0.0) return 0.0;
    double base_start = peak_alt - shear;
    if (h <= 0.0) v = surface;
    else if (h < base_start) v = base_start > 0 ? surface + (peak - surface) * 0.5 * (h / base_start) : peak;
    else if (h <= peak_alt) {
        double v0 = surface + 0.5 * (peak - surface);
        v = v0 + (peak - v0) * (h - base_start) / shear;
    } else if (h <= peak_alt + decay) v = peak * (1.0 - (h - peak_alt) / decay);
    else v = 0.0;
    double thick = p[P_W_GUST_THICK];
    double half = 0.5 * thick;
    double dh = h - (p[P_W_GUST_ALT] - half);
    if (gust != 0.0 && 0.0 <= dh && dh <= thick) v += 0.5 * gust * (1.0 - cos(2.0 * M_PI * dh / thick));
    return v;
}

static void gravity(const Core *c, double x, double y, double z, double *g) {
    const double *p = c->p;
    double r2 = x * x + y * y + z * z;
    double r = sqrt(r2);
    double s = z / r;
    double rho = p[P_RE] / r;
    double rho2 = rho * rho;
    double s2 = s * s;
    double j2 = p[P_J2], j3 = p[P_J3], j4 = p[P_J4];
    double c1 = -1.0 + rho2 * (3.0 * j2 * (1.5 * s2 - 0.5) + 4.0 * j3 * rho * (2.5 * s2 * s - 1.5 * s)
                               + 5.0 * j4 * rho2 * (4.375 * s2 * s2 - 3.75 * s2 + 0.375));
    double c2 = rho2 * (j2 * 3.0 * s + rho * j3 * (7.5 * s2 - 1.5) + rho2 * j4 * (17.5 * s2 * s - 7.5 * s));
    double k = p[P_MU] / r2;
    double a_r = k * (c1 + c2 * s) / r;
    g[0] = a_r * x;
    g[1] = a_r * y;
    g[2] = a_r * z - k * c2;
}

static void environment(Core *c, double t, const double *x, Env *e) {
    const double *p = c->p;
    double rx = x[RX], ry = x[RY], rz = x[RZ], vx = x[VX], vy = x[VY], vz = x[VZ];
    double q1 = x[Q1], q2 = x[Q2], q3 = x[Q3], q4 = x[Q4];
    mass_properties(c, propellant_consumed(c, t), e);
    geodetic_altitude(c, rx, ry, rz, &e->h, &e->lat);
    double h = e->h, lat = e->lat;
    double rho, p0, a;
    atmosphere(c, h, &rho, &p0, &a);
    double *m = e->c; /* C^{B/I}, eq 2.14 */
    m[0] = 1 - 2 * (q2 * q2 + q3 * q3); m[1] = 2 * (q1 * q2 + q3 * q4); m[2] = 2 * (q1 * q3 - q2 * q4);
    m[3] = 2 * (q1 * q2 - q3 * q4); m[4] = 1 - 2 * (q1 * q1 + q3 * q3); m[5] = 2 * (q2 * q3 + q1 * q4);
    m[6] = 2 * (q1 * q3 + q2 * q4); m[7] = 2 * (q2 * q3 - q1 * q4); m[8] = 1 - 2 * (q1 * q1 + q2 * q2);

    double we = p[P_OMEGA];
    double vrx = vx + we * ry, vry = vy - we * rx, vrz = vz;
    double speed = wind_speed(p, h), w_e = 0.0, w_n = 0.0;
    if (speed != 0.0) {
        w_e = -speed * sin(p[P_W_FROM_AZ]);
        w_n = -speed * cos(p[P_W_FROM_AZ]);
    }
    if (w_e != 0.0 || w_n != 0.0) {
        double lon = atan2(ry, rx);
        double sl = sin(lat), cl = cos(lat), so = sin(lon), co = cos(lon);
        vrx -= -so * w_e - sl * co * w_n;
        vry -= co * w_e - sl * so * w_n;
        vrz -= cl * w_n;
    }
    double bx = m[0] * vrx + m[1] * vry + m[2] * vrz;
    double by = m[3] * vrx + m[4] * vry + m[5] * vrz;
    double bz = m[6] * vrx + m[7] * vry + m[8] * vrz;
    double vm = sqrt(bx * bx + by * by + bz * bz);
    if (vm < 1e-9) {
        e->vm = e->mach = e->qbar = e->alpha = e->beta = 0.0;
    } else {
        double sb = by / vm;
        sb = sb < 1.0 ? sb : 1.0;   /* min(1.0, .) */
        sb = sb > -1.0 ? sb : -1.0; /* max(-1.0, .) */
        e->alpha = atan2(bz, bx);
        e->beta = asin(sb);
        e->vm = vm;
        e->mach = vm / a;
        e->qbar = 0.5 * rho * vm * vm;
    }
    multitable(&c->aero, N_COEF, e->mach, e->coef);
    for (int k = 0; k < N_COEF; k++) e->coef[k] *= p[P_COEF_SCALE + k];
    const double *k = e->coef; /* C_A, C_Y_beta, C_N0, C_N_alpha, C_Mr_beta, C_Mp0, C_Mp_alpha, C_My_beta */
    double la0 = -(p[P_X_A] - e->cg[0]), la1 = 0.0 - e->cg[1], la2 = -(0.0 - e->cg[2]);
    double qs = e->qbar * p[P_S_REF];
    double drag = k[0] * qs - table1d(&c->base_force, h);
    double side = k[1] * e->beta * qs;
    double normal = (k[2] + k[3] * e->alpha) * qs;
    double fx = -drag, fy = side, fz = -normal;
    double qsb = qs * p[P_B_REF];
    e->f_aero[0] = fx; e->f_aero[1] = fy; e->f_aero[2] = fz;
    e->m_aero[0] = la1 * fz - la2 * fy + k[4] * e->beta * qsb;
    e->m_aero[1] = la2 * fx - la0 * fz + (k[5] + k[6] * e->alpha) * qsb;
    e->m_aero[2] = la0 * fy - la1 * fx + k[7] * e->beta * qsb;
    if (t >= p[P_BURNOUT]) e->thrust = 0.0;
    else {
        double th = p[P_THRUST_SCALE] * table1d(&c->vac_thrust, t) - p0 * p[P_EXIT_AREA];
        e->thrust = th > 0.0 ? th : 0.0; /* max(0.0, .) */
    }
    e->lever_g[0] = -(p[P_X_G] - e->cg[0]);
    e->lever_g[1] = 0.0 - e->cg[1];
    e->lever_g[2] = -(0.0 - e->cg[2]);
    gravity(c, rx, ry, rz, e->g);
}

/* ------------------------------------------------------------------ the derivatives (A.1-A.5) */

static double clip(double x, double lim) { return x > lim ? lim : (x < -lim ? -lim : x); }

static void derivatives(Core *c, double t, const double *x, const double *u, double *dx) {
    const double *p = c->p;
    Env e;
    int order = (int)p[P_ACT_ORDER];
    double dy = x[DY], dz = x[DZ];
    if (order != 0) {
        double lim = p[P_ACT_LIMIT];
        /* min(lim, max(-lim, x)) */
        dy = dy > -lim ? dy : -lim; dy = dy < lim ? dy : lim;
        dz = dz > -lim ? dz : -lim; dz = dz < lim ? dz : lim;
    }
    environment(c, t, x, &e);
    double th = e.thrust;
    double fr0 = th, fr1 = -th * dz, fr2 = th * dy;
    const double *lg = e.lever_g;
    double mr0 = lg[1] * fr2 - lg[2] * fr1, mr1 = lg[2] * fr0 - lg[0] * fr2, mr2 = lg[0] * fr1 - lg[1] * fr0;
    double fbx = e.f_aero[0] + fr0, fby = e.f_aero[1] + fr1, fbz = e.f_aero[2] + fr2;
    const double *m = e.c;
    double mass = e.mass;
    dx[RX] = x[VX]; dx[RY] = x[VY]; dx[RZ] = x[VZ];
    dx[VX] = (m[0] * fbx + m[3] * fby + m[6] * fbz) / mass + e.g[0];
    dx[VY] = (m[1] * fbx + m[4] * fby + m[7] * fbz) / mass + e.g[1];
    dx[VZ] = (m[2] * fbx + m[5] * fby + m[8] * fbz) / mass + e.g[2];

    double wp = x[WP], wq = x[WQ], wr = x[WR];
    const double *in = e.inertia, *ai = e.inertia_inv;
    double t0 = e.m_aero[0] + mr0 + u[2], t1 = e.m_aero[1] + mr1, t2 = e.m_aero[2] + mr2;
    double h0 = in[0] * wp + in[1] * wq + in[2] * wr;
    double h1 = in[3] * wp + in[4] * wq + in[5] * wr;
    double h2 = in[6] * wp + in[7] * wq + in[8] * wr;
    double r0 = t0 - (wq * h2 - wr * h1), r1 = t1 - (wr * h0 - wp * h2), r2 = t2 - (wp * h1 - wq * h0);
    dx[WP] = ai[0] * r0 + ai[1] * r1 + ai[2] * r2;
    dx[WQ] = ai[3] * r0 + ai[4] * r1 + ai[5] * r2;
    dx[WR] = ai[6] * r0 + ai[7] * r1 + ai[8] * r2;

    double q1 = x[Q1], q2 = x[Q2], q3 = x[Q3], q4 = x[Q4]; /* eq 2.12 */
    dx[Q1] = 0.5 * (wr * q2 - wq * q3 + wp * q4);
    dx[Q2] = 0.5 * (-wr * q1 + wp * q3 + wq * q4);
    dx[Q3] = 0.5 * (wq * q1 - wp * q2 + wr * q4);
    dx[Q4] = 0.5 * (-wp * q1 - wq * q2 - wr * q3);

    if (order == 0) {
        dx[DY] = dx[DZ] = dx[DYD] = dx[DZD] = 0.0;
    } else {
        double lim = p[P_ACT_LIMIT];
        for (int axis = 0; axis < 2; axis++) {
            double cmd = clip(u[axis], lim), d = x[DY + axis], dd = x[DYD + axis];
            if (order == 1) {
                double rate = (cmd - d) / p[P_ACT_TAU];
                if (p[P_ACT_RATE_LIMIT] > 0) rate = clip(rate, p[P_ACT_RATE_LIMIT]);
                dx[DY + axis] = rate;
                dx[DYD + axis] = 0.0;
            } else {
                double wn = p[P_ACT_WN];
                dx[DY + axis] = dd;
                dx[DYD + axis] = wn * wn * (cmd - d) - 2.0 * p[P_ACT_ZETA] * wn * dd;
            }
        }
    }
}

static double ideal_update(const double *p, double cmd, double delta, double dt) {
    double c = clip(cmd, p[P_ACT_LIMIT]);
    if (p[P_ACT_RATE_LIMIT] > 0) return delta + clip(c - delta, p[P_ACT_RATE_LIMIT] * dt);
    return c;
}

/* n RK4 sub-steps of h / n from t; 0, or the index + 1 of the sub-step whose state is not finite */
static int integrate(Core *c, double *x, double t, double h, long n, const double *u) {
    double dt = h / (double)n, k1[NX], k2[NX], k3[NX], k4[NX], xs[NX];
    for (long step = 0; step < n; step++) {
        double ts = t + (double)step * dt;
        if ((int)c->p[P_ACT_ORDER] == 0) {
            x[DY] = ideal_update(c->p, u[0], x[DY], dt);
            x[DZ] = ideal_update(c->p, u[1], x[DZ], dt);
        }
        double half = 0.5 * dt;
        derivatives(c, ts, x, u, k1);
        for (int i = 0; i < NX; i++) xs[i] = x[i] + half * k1[i];
        derivatives(c, ts + 0.5 * dt, xs, u, k2);
        for (int i = 0; i < NX; i++) xs[i] = x[i] + half * k2[i];
        derivatives(c, ts + 0.5 * dt, xs, u, k3);
        for (int i = 0; i < NX; i++) xs[i] = x[i] + dt * k3[i];
        derivatives(c, ts + dt, xs, u, k4);
        double sixth = dt / 6.0;
        for (int i = 0; i < NX; i++) x[i] = x[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        double norm = sqrt(pow(x[Q1], 2.0) + pow(x[Q2], 2.0) + pow(x[Q3], 2.0) + pow(x[Q4], 2.0));
        for (int i = Q1; i <= Q4; i++) x[i] /= norm;
        for (int i = 0; i < NX; i++)
            if (!isfinite(x[i])) return (int)(step + 1);
    }
    return 0;
}

/* ------------------------------------------------------------------------- the Python module */

static const char CAPSULE[] = "aresi.vehicle.compiled_step";

static void core_free(PyObject *capsule) {
    Core *c = PyCapsule_GetPointer(capsule, CAPSULE);
    if (c) { free(c->storage); free(c); }
}

static Core *core_of(PyObject *capsule) { return PyCapsule_GetPointer(capsule, CAPSULE); }

/* new(blob, sizes): blob a contiguous float64 buffer holding the parameters, then the tables;
 * sizes (n_vac, n_flow, n_mass, n_aero, n_base, n_atm) their point counts */
static PyObject *core_new(PyObject *self, PyObject *args) {
    Py_buffer buf;
    int n_vac, n_flow, n_mass, n_aero, n_base, n_atm;
    if (!PyArg_ParseTuple(args, "y*(iiiiii)", &buf, &n_vac, &n_flow, &n_mass, &n_aero, &n_base, &n_atm))
        return NULL;
    Py_ssize_t need = N_PARAM + 2 * n_vac + 3 * n_flow + (1 + N_MASS_COLS) * (Py_ssize_t)n_mass
                      + (1 + N_COEF) * (Py_ssize_t)n_aero + 2 * n_base + 3 * n_atm;
    if (n_vac < 2 || n_flow < 2 || n_mass < 2 || n_aero < 2 || n_base < 2 || n_atm < 2
        || buf.len != need * (Py_ssize_t)sizeof(double)) {
        PyBuffer_Release(&buf);
        PyErr_SetString(PyExc_ValueError, "compiled vehicle step: the packed tables do not match their sizes");
        return NULL;
    }
    Core *c = calloc(1, sizeof *c);
    double *s = c ? malloc((size_t)need * sizeof(double)) : NULL;
    if (!s) {
        free(c);
        PyBuffer_Release(&buf);
        return PyErr_NoMemory();
    }
    memcpy(s, buf.buf, (size_t)buf.len);
    PyBuffer_Release(&buf);
    c->storage = s;
    memcpy(c->p, s, sizeof c->p);
    const double *q = s + N_PARAM;
    Table *tabs[] = {&c->vac_thrust, &c->mass_flow, &c->mass, &c->aero, &c->base_force};
    int sizes[] = {n_vac, n_flow, n_mass, n_aero, n_base}, cols[] = {1, 1, N_MASS_COLS, N_COEF, 1};
    for (int k = 0; k < 5; k++) {
        tabs[k]->n = sizes[k];
        tabs[k]->x = q;
        tabs[k]->y = q + sizes[k];
        q += (Py_ssize_t)sizes[k] * (1 + cols[k]);
    }
    c->cum = q; q += n_flow;
    c->atm_n = n_atm;
    c->atm_log_rho = q; q += n_atm;
    c->atm_log_p = q; q += n_atm;
    c->atm_a = q;
    PyObject *capsule = PyCapsule_New(c, CAPSULE, core_free);
    if (!capsule) { free(s); free(c); }
    return capsule;
}

static int writable_doubles(PyObject *obj, Py_buffer *view, Py_ssize_t n, const char *what) {
    if (PyObject_GetBuffer(obj, view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0) return -1;
    if (view->len != n * (Py_ssize_t)sizeof(double)) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_ValueError, "compiled vehicle step: %s must hold %zd float64 values", what, n);
        return -1;
    }
    return 0;
}

/* step(core, x, out, t, h, n, u_y, u_z, t_rcs): advances the float64 state x in place over [t, t + h]
 * in n sub-steps and writes the environment at t + h to out. Returns None, or the start time of
 * the sub-step whose state became non-finite (x then holds that state). */
static PyObject *core_step(PyObject *self, PyObject *args) {
    PyObject *capsule, *xo, *oo;
    double t, h, u[3];
    long n;
    if (!PyArg_ParseTuple(args, "OOOddlddd", &capsule, &xo, &oo, &t, &h, &n, &u[0], &u[1], &u[2])) return NULL;
    Core *c = core_of(capsule);
    if (!c) return NULL;
    if (n < 1) {
        PyErr_SetString(PyExc_ValueError, "compiled vehicle step: n must be >= 1");
        return NULL;
    }
    Py_buffer xv, ov;
    if (writable_doubles(xo, &xv, NX, "the state") < 0) return NULL;
    if (writable_doubles(oo, &ov, N_OUT, "the output buffer") < 0) {
        PyBuffer_Release(&xv);
        return NULL;
    }
    double *x = xv.buf, *out = ov.buf;
    int bad = integrate(c, x, t, h, n, u);
    PyObject *result;
    if (bad) {
        result = PyFloat_FromDouble(t + (double)(bad - 1) * (h / (double)n));
    } else {
        Env e;
        environment(c, t + h, x, &e);
        out[O_H] = e.h; out[O_LAT] = e.lat; out[O_VM] = e.vm; out[O_MACH] = e.mach; out[O_QBAR] = e.qbar;
        out[O_ALPHA] = e.alpha; out[O_BETA] = e.beta;
        memcpy(out + O_COEF, e.coef, sizeof e.coef);
        out[O_THRUST] = e.thrust; out[O_MASS] = e.mass;
        memcpy(out + O_CG, e.cg, sizeof e.cg);
        out[O_IXX] = e.inertia[0]; out[O_IYY] = e.inertia[4]; out[O_IZZ] = e.inertia[8];
        result = Py_NewRef(Py_None);
    }
    PyBuffer_Release(&xv);
    PyBuffer_Release(&ov);
    return result;
}

static PyMethodDef methods[] = {
    {"new", core_new, METH_VARARGS, "new(blob, sizes) -> core: the packed tables and parameters"},
    {"step", core_step, METH_VARARGS, "step(core, x, out, t, h, n, u_y, u_z, t_rcs) -> None or failure time"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_compiled_step",
    .m_doc = "The vehicle's RK4 step in C (components/vehicle/compiled_step.py).",
    .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__compiled_step(void) {
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    if (PyModule_AddIntConstant(m, "N_PARAM", N_PARAM) < 0 || PyModule_AddIntConstant(m, "N_OUT", N_OUT) < 0
        || PyModule_AddStringConstant(m, "SOURCE_SHA256", SOURCE_SHA256) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
