/* kinetic_rhs.c -- the right-hand side of the truncated kinetic equations (paper Sec. 4,
 * docs/models.md §3 and §5) and its analytic Jacobian, for the gel and the paper systems.
 *
 * Both systems share one right-hand side: the coefficients of every term depend on the state
 * only through the aggregates S = sum n u_n, w3 = 3 u_3 and G, so they are computed once per
 * evaluation with forward-mode derivatives in (S, w3, G) (the "dual" helpers), which gives the
 * analytic Jacobian as "structured part + rank-3 aggregate part" without separate algebra.
 * With w_n = n u_n:
 *   du_n = cC C_n - cF w_n + ce (w_{n+1} - w_n [n>=4]) + c3 [n=3],  C_n = (w*w)_{n+4},
 *   dG   = dGe + cG (m2 - 4 S) + cC T,   dlost_cells = cC Tc,
 * where T, Tc are the side and cell mass of sol-sol products above n_max. For "paper" G is
 * the lost side mass and takes no part in draws (then cG = dGe = 0). The creation term C is
 * one self-convolution (conv.c): O(n_max log n_max) by FFT, the Jacobian O(n_max^2). */
#include "kinetic_rhs.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

/* ---- forward-mode derivatives in (S, w3, G) ---- */

typedef struct {
    double v, d[3];
} dual;

static dual dconst(double v)
{
    return (dual){v, {0, 0, 0}};
}
static dual dvar(double v, int i)
{
    dual r = dconst(v);
    r.d[i] = 1;
    return r;
}
static dual dadd(dual a, dual b)
{
    for (int i = 0; i < 3; i++)
        a.d[i] += b.d[i];
    a.v += b.v;
    return a;
}
static dual dsub(dual a, dual b)
{
    for (int i = 0; i < 3; i++)
        a.d[i] -= b.d[i];
    a.v -= b.v;
    return a;
}
static dual dmul(dual a, dual b)
{
    dual r = dconst(a.v * b.v);
    for (int i = 0; i < 3; i++)
        r.d[i] = a.d[i] * b.v + a.v * b.d[i];
    return r;
}
static dual ddiv(dual a, dual b)
{
    dual r = dconst(a.v / b.v);
    for (int i = 0; i < 3; i++)
        r.d[i] = (a.d[i] - r.v * b.d[i]) / b.v;
    return r;
}
static dual dscale(double c, dual a)
{
    a.v *= c;
    for (int i = 0; i < 3; i++)
        a.d[i] *= c;
    return a;
}

typedef struct {
    dual cC, cF, ce, c3, cG, dGe;
} kin_coef;

/* Face-merge coefficients of F(u, g) with total side mass St = S + g in the pool. */
static void face_coef(dual S, dual w3, dual g, bool with_gel, kin_coef *k)
{
    dual one = dconst(1);
    dual St = with_gel ? dadd(S, g) : S;
    dual p3 = ddiv(w3, St);
    dual Z = dsub(one, dmul(p3, p3));
    dual ZSt = dmul(Z, St);
    k->cC = ddiv(one, dmul(ZSt, St));
    k->c3 = ddiv(dscale(2, dmul(p3, p3)), Z);
    if (!with_gel) {
        k->cF = ddiv(dconst(2), ZSt);
        k->cG = dconst(0);
        return;
    }
    /* b = pg (1 + 1/(1 - pg)) = g/St + g/S: gel-sol pairs, gel drawn first or second */
    dual b = dadd(ddiv(g, St), ddiv(g, S));
    dual pg = ddiv(g, St);
    k->cF = ddiv(dadd(dscale(2, dsub(one, pg)), b), ZSt);
    k->cG = ddiv(b, ZSt);
}

/* All coefficients at aggregates (S, w3, G); returns KIN_REGULAR or where it is singular. */
static int coefficients(kin_system sys, double S, double w3, double G, kin_coef *k)
{
    if (G < 0) G = 0; /* solver noise; G is a nonnegative mass */
    double tot = S + G;
    if (!(S > 0) || !(tot > 0)) return KIN_SING_S;
    if (!(S - w3 > KIN_SING_EPS * tot)) return KIN_SING_STILDE;
    dual Sd = dvar(S, 0), w3d = dvar(w3, 1), Gd = dvar(G, 2);
    dual Sv = dsub(Sd, w3d);
    if (sys == KIN_SYS_PAPER) {
        face_coef(Sd, w3d, Gd, false, k);
        k->ce = ddiv(dconst(2), Sv);
        k->dGe = dconst(0);
        return KIN_REGULAR;
    }
    if (!(S > KIN_SING_EPS * tot)) return KIN_SING_SOL;
    /* edge merging over sol n >= 4 and the gel; the gel is drawn at most once */
    dual E = dadd(Sv, Gd);
    dual peg = ddiv(Gd, E);
    dual e = dadd(dsub(dconst(2), peg), ddiv(Gd, Sv)); /* pe_g/(1 - pe_g) = G / S~ */
    k->ce = ddiv(e, E);
    k->dGe = dscale(-1, dmul(peg, dsub(dconst(2), peg)));
    dual q = ddiv(Sv, E);
    q = dmul(q, q); /* the gel was not drawn for edge merging */
    kin_coef k1, k0;
    face_coef(Sd, w3d, Gd, true, &k1);
    face_coef(Sd, w3d, Gd, false, &k0);
    dual nq = dsub(dconst(1), q);
    k->cC = dadd(dmul(q, k1.cC), dmul(nq, k0.cC));
    k->cF = dadd(dmul(q, k1.cF), dmul(nq, k0.cF));
    k->c3 = dadd(dmul(q, k1.c3), dmul(nq, k0.c3));
    k->cG = dmul(q, k1.cG);
    return KIN_REGULAR;
}

/* Workspace for one n_max: all of it is scratch, rewritten by every evaluation. */
struct kin_rhs {
    kin_system sys;
    size_t nmax;
    double *w;       /* w[n - 3] = n u_n, n = 3..nmax */
    double *cb;      /* the convolution (w*w)_k, k = 0..nmax-2 */
    double *sw, *sj; /* suffix sums of w_k and k w_k, indices 0..nmax+1 */
    conv *cv;
    /* the last regular evaluation, for kin_rhs_jv and kin_rhs_psolve */
    kin_coef k;
    double S, m2, T, Tc;
    bool lin; /* the fields above (and w, cb, sw, sj) describe a regular state */
    /* kin_rhs_psolve: the preconditioner's diagonal pd and superdiagonal pu at the last
     * evaluation, and its factors for that and gamma pg: z_n = pa_n r_n + pb_n z_{n+1} */
    double *pd, *pu;
    bool du_ok;
    double *pa, *pb, pg;
    bool p_ok;
};

kin_rhs *kin_rhs_alloc(kin_system sys, size_t nmax, conv_method cm)
{
    if (nmax < 6) return NULL;
    kin_rhs *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->sys = sys;
    r->nmax = nmax;
    r->w = calloc(nmax, sizeof *r->w);
    r->cb = calloc(nmax, sizeof *r->cb);
    r->sw = calloc(nmax + 2, sizeof *r->sw);
    r->sj = calloc(nmax + 2, sizeof *r->sj);
    r->cv = conv_alloc(nmax - 2, nmax - 1, cm);
    if (!r->w || !r->cb || !r->sw || !r->sj || !r->cv) {
        kin_rhs_free(r);
        return NULL;
    }
    return r;
}

int kin_rhs_want_jv(kin_rhs *r)
{
    if (!r->pa) r->pa = calloc(r->nmax + 1, sizeof *r->pa);
    if (!r->pb) r->pb = calloc(r->nmax + 1, sizeof *r->pb);
    if (!r->pd) r->pd = calloc(r->nmax + 1, sizeof *r->pd);
    if (!r->pu) r->pu = calloc(r->nmax + 1, sizeof *r->pu);
    return r->pa && r->pb && r->pd && r->pu ? 0 : -1;
}

void kin_rhs_free(kin_rhs *r)
{
    if (!r) return;
    free(r->w);
    free(r->cb);
    free(r->sw);
    free(r->sj);
    free(r->pa);
    free(r->pb);
    free(r->pd);
    free(r->pu);
    conv_free(r->cv);
    free(r);
}

void kin_rhs_set_tilt(kin_rhs *r, bool on)
{
    conv_set_tilt(r->cv, on);
}

const conv *kin_rhs_conv(const kin_rhs *r)
{
    return r->cv;
}

/* ---- right-hand side and Jacobian ---- */

int kin_rhs_eval(kin_rhs *s, const double *y, double *f, double *jac)
{
    const size_t N = s->nmax, dim = N;
    const double *u = y + 2 - 3; /* u[n] = u_n for n = 3..N */
    double *w = s->w - 3;        /* w[n] = n u_n */
    /* suffix sums sw[j] = sum_{k>=j} w_k, sj[j] = sum_{k>=j} k w_k, zero above N, small terms
     * first: S = sw[3] and m2 = sj[3] */
    double *sw = s->sw, *sj = s->sj;
    sw[N + 1] = sj[N + 1] = 0;
    for (size_t n = N; n >= 3; n--) {
        w[n] = (double)n * u[n];
        sw[n] = sw[n + 1] + w[n];
        sj[n] = sj[n + 1] + (double)n * w[n];
    }
    const double S = sw[3], m2 = sj[3];
    const double w3 = w[3], G = s->sys == KIN_SYS_GEL ? y[0] : 0;
    kin_coef k;
    s->lin = false;
    s->du_ok = false;
    s->p_ok = false;
    int rc = coefficients(s->sys, S, w3, G, &k);
    if (rc) return rc;
    if (conv_self(s->cv, s->w, s->cb)) return KIN_SING_FFT;
    const double *C = s->cb - 2; /* C[n] = (w*w)_{n+4} */
    /* tails: ordered pairs (i, j) with i + j - 4 > N */
    double T = 0, Tc = 0;
    for (size_t i = 5; i <= N; i++) {
        size_t j0 = N + 5 - i;
        T += w[i] * (((double)i - 4) * sw[j0] + sj[j0]);
        Tc += w[i] * sw[j0];
    }
    double *fu = f + 2 - 3;
    for (size_t n = 3; n <= N; n++) {
        double edge = (n < N ? w[n + 1] : 0) - (n >= 4 ? w[n] : 0);
        fu[n] = k.cC.v * C[n] - k.cF.v * w[n] + k.ce.v * edge + (n == 3 ? k.c3.v : 0);
    }
    f[0] = k.dGe.v + k.cG.v * (m2 - 4 * S) + k.cC.v * T;
    f[1] = k.cC.v * Tc;
    s->k = k;
    s->S = S;
    s->m2 = m2;
    s->T = T;
    s->Tc = Tc;
    s->lin = true;
    if (!jac) return KIN_REGULAR;

    /* J = structured part + sum_a (d f / d A_a) (d A_a / d y), A = (S, w3, G) */
    memset(jac, 0, dim * dim * sizeof *jac);
    for (size_t n = 3; n <= N; n++) {
        double *row = jac + (n - 1) * dim;
        double edge = (n < N ? w[n + 1] : 0) - (n >= 4 ? w[n] : 0);
        double R[3];
        for (int a = 0; a < 3; a++)
            R[a] =
                k.cC.d[a] * C[n] - k.cF.d[a] * w[n] + k.ce.d[a] * edge + (n == 3 ? k.c3.d[a] : 0);
        for (size_t m = 3; m <= N; m++)
            row[m - 1] = (double)m * R[0];
        row[3 - 1] += 3 * R[1];
        row[0] = R[2];
        for (size_t m = 3; m <= n + 1 && m <= N; m++) /* d C_n / d u_m = 2 m w_{n+4-m} */
            row[m - 1] += 2 * k.cC.v * (double)m * w[n + 4 - m];
        row[n - 1] -= (k.cF.v + (n >= 4 ? k.ce.v : 0)) * (double)n;
        if (n < N) row[n] += k.ce.v * (double)(n + 1);
    }
    double RG[3], RC[3];
    for (int a = 0; a < 3; a++) {
        RG[a] = k.dGe.d[a] + k.cG.d[a] * (m2 - 4 * S) + k.cC.d[a] * T;
        RC[a] = k.cC.d[a] * Tc;
    }
    double *rg = jac, *rcl = jac + dim;
    for (size_t m = 3; m <= N; m++) {
        double dm = (double)m;
        rg[m - 1] = dm * RG[0] + k.cG.v * (dm * dm - 4 * dm);
        rcl[m - 1] = dm * RC[0];
        if (m >= 5) { /* partners j >= N + 5 - m land above N */
            size_t j0 = N + 5 - m;
            rg[m - 1] += 2 * k.cC.v * dm * ((dm - 4) * sw[j0] + sj[j0]);
            rcl[m - 1] += 2 * k.cC.v * dm * sw[j0];
        }
    }
    rg[3 - 1] += 3 * RG[1];
    rcl[3 - 1] += 3 * RC[1];
    rg[0] = RG[2];
    rcl[0] = RC[2];
    return KIN_REGULAR;
}

const char *kin_sing_text(int code)
{
    switch (code) {
    case KIN_SING_S:
        return "S -> 0: no sol sides left";
    case KIN_SING_STILDE:
        return "S~ -> 0 and p3 -> 1: no sol cell with >= 4 sides to merge";
    case KIN_SING_SOL:
        return "S/(S+G) -> 0: the gel holds all sides";
    case KIN_SING_FFT:
        return "FFT failure";
    }
    return "regular";
}

void kin_truncate(double *y, size_t nmax, size_t n2)
{
    double cells = 0, sides = 0;
    for (size_t n = nmax; n > n2; n--) { /* small terms first */
        cells += y[n - 1];
        sides += (double)n * y[n - 1];
        y[n - 1] = 0;
    }
    y[0] += sides;
    y[1] += cells;
}

int kin_rhs_du3(kin_system sys, const double *y, size_t nmax, double *du3)
{
    double S = 0;
    for (size_t n = nmax; n >= 3; n--)
        S += (double)n * y[n - 1];
    double w3 = 3 * y[2], w4 = 4 * y[3], G = sys == KIN_SYS_GEL ? y[0] : 0;
    kin_coef k;
    int rc = coefficients(sys, S, w3, G, &k);
    if (rc) return rc;
    /* row 3 of the right-hand side: C_3 = (w*w)_7 = 2 w3 w4, edge gain w4, no edge loss */
    *du3 = k.cC.v * 2 * w3 * w4 - k.cF.v * w3 + k.ce.v * w4 + k.c3.v;
    return KIN_REGULAR;
}

/* ---- Jacobian-vector product and preconditioner at the last evaluation ---- */

/* The aggregate part of row n's structured terms at the last evaluation: sum_a R_a dA_a, where
 * R_a = d(du_n)/dA_a (A = (S, w3, G)) = cC_a C_n - cF_a w_n + ce_a edge_n + c3_a [n = 3], written
 * with the coefficients' derivatives along dA (along): three numbers per direction, so no table
 * of R per row is kept or read. */
static double along(const dual *c, const double *dA)
{
    return c->d[0] * dA[0] + c->d[1] * dA[1] + c->d[2] * dA[2];
}

typedef struct {
    double cC, cF, ce, c3;
} row_dir;

static row_dir row_direction(const kin_coef *k, const double *dA)
{
    return (row_dir){along(&k->cC, dA), along(&k->cF, dA), along(&k->ce, dA), along(&k->c3, dA)};
}

static double row_aggregate(const kin_rhs *s, const row_dir *d, size_t n)
{
    const size_t N = s->nmax;
    const double *w = s->w - 3, *C = s->cb - 2;
    double edge = (n < N ? w[n + 1] : 0) - (n >= 4 ? w[n] : 0);
    return d->cC * C[n] - d->cF * w[n] + d->ce * edge + (n == 3 ? d->c3 : 0);
}

/* The same rows of the dense Jacobian kin_rhs_eval builds, applied to v without forming it:
 * J v = (aggregate part) + 2 cC (x*w)_{n+4} - loss n v_n + ce (n+1) v_{n+1}, x_m = m v_m. */
int kin_rhs_jv(kin_rhs *s, const double *v, double *out)
{
    if (!s->lin || !s->pa) return KIN_SING_S;
    const size_t N = s->nmax;
    const double *vu = v + 2 - 3, *sw = s->sw, *sj = s->sj;
    /* x is written straight into the convolution's operand, and its product read straight from
     * the convolution's outputs (conv_cross_last in halves): two passes fewer */
    double *x = conv_cross_last_operand(s->cv) - 3, *ou = out + 2 - 3;
    const kin_coef *k = &s->k;
    double sigma = 0; /* dS along v */
    double gsum = 0, gtail = 0, ctail = 0;
    for (size_t m = N; m >= 3; m--) {
        double dm = (double)m;
        x[m] = dm * vu[m];
        sigma += x[m];
        gsum += (dm * dm - 4 * dm) * vu[m];
        if (m >= 5) {
            size_t j0 = N + 5 - m;
            gtail += x[m] * ((dm - 4) * sw[j0] + sj[j0]);
            ctail += x[m] * sw[j0];
        }
    }
    const double dA[3] = {sigma, 3 * vu[3], s->sys == KIN_SYS_GEL ? v[0] : 0};
    double sc;
    const double *X = conv_cross_last_run(s->cv, s->w, &sc);
    if (!X) return KIN_SING_FFT;
    X -= 2; /* X[n] sc = (x*w)_{n+4} */
    const row_dir d = row_direction(k, dA);
    const double *w = s->w - 3, *C = s->cb - 2, c2 = 2 * k->cC.v, lf = k->cF.v + k->ce.v;
    ou[3] = row_aggregate(s, &d, 3) + c2 * (X[3] * sc) - k->cF.v * 3 * vu[3] + k->ce.v * 4 * vu[4];
    for (size_t n = 4; n < N; n++) { /* row_aggregate's terms, without its branches */
        double dn = (double)n, agg = d.cC * C[n] - d.cF * w[n] + d.ce * (w[n + 1] - w[n]);
        ou[n] = agg + c2 * (X[n] * sc) - lf * dn * vu[n] + k->ce.v * (dn + 1) * vu[n + 1];
    }
    ou[N] = row_aggregate(s, &d, N) + c2 * (X[N] * sc) - lf * (double)N * vu[N];
    double RG[3], RC[3];
    for (int a = 0; a < 3; a++) {
        RG[a] = k->dGe.d[a] + k->cG.d[a] * (s->m2 - 4 * s->S) + k->cC.d[a] * s->T;
        RC[a] = k->cC.d[a] * s->Tc;
    }
    out[0] = RG[0] * dA[0] + RG[1] * dA[1] + RG[2] * dA[2] + k->cG.v * gsum + 2 * k->cC.v * gtail;
    out[1] = RC[0] * dA[0] + RC[1] * dA[1] + RC[2] * dA[2] + 2 * k->cC.v * ctail;
    return KIN_REGULAR;
}

/* P = I - gamma (D + U): D the Jacobian's diagonal, U its superdiagonal among the u_n (the
 * edge-merge gain and the neighbouring creation and aggregate terms); the gel and lost-cell
 * rows keep only their diagonal. The loss rate that makes the system stiff grows like n and
 * sits on D, so P catches the stiffness; solved by back substitution in O(n_max). D and U are
 * computed once per linearisation, the factors once per gamma (CVODE solves with the same
 * gamma a few times), so a solve is multiply-adds, not divisions. */
int kin_rhs_psolve(kin_rhs *s, const double *r, double *z, double gamma)
{
    if (!s->lin || !s->pa) return KIN_SING_S;
    const size_t N = s->nmax;
    const kin_coef *k = &s->k;
    if (!s->du_ok) {
        const double *w = s->w - 3;
        const double c2 = 2 * k->cC.v, eS[3] = {1, 0, 0}, e3[3] = {0, 1, 0};
        const row_dir dS = row_direction(k, eS), d3 = row_direction(k, e3);
        for (size_t n = 3; n <= N; n++) {
            const double dn = (double)n, R0 = row_aggregate(s, &dS, n);
            s->pd[n] = dn * R0 + (n == 3 ? 3 * row_aggregate(s, &d3, 3) : 0) + c2 * dn * w[4] -
                       (k->cF.v + (n >= 4 ? k->ce.v : 0)) * dn;
            s->pu[n] = n < N ? (dn + 1) * (R0 + c2 * w[3] + k->ce.v) : 0;
        }
        s->du_ok = true;
    }
    if (!s->p_ok || s->pg != gamma) {
        for (size_t n = 3; n <= N; n++) {
            double p = 1 - gamma * s->pd[n];
            if (!(fabs(p) > 1e-12)) p = 1; /* no preconditioning on a (near) singular row */
            s->pa[n] = 1 / p;
            s->pb[n] = gamma * s->pu[n] * s->pa[n];
        }
        s->pg = gamma;
        s->p_ok = true;
    }
    /* z_n = a_n + b_n z_{n+1} (a_n = pa_n r_n, b_n = pb_n) two rows at a time, z_n = (a_n + b_n
     * a_{n+1}) + b_n b_{n+1} z_{n+2}: two independent chains of multiply-adds, not one */
    const double *ru = r + 2 - 3, *pa = s->pa, *pb = s->pb;
    double *zu = z + 2 - 3;
    zu[N] = pa[N] * ru[N];
    zu[N - 1] = pa[N - 1] * ru[N - 1] + pb[N - 1] * zu[N];
    for (size_t n = N - 2; n >= 3; n--) {
        double an = pa[n] * ru[n], an1 = pa[n + 1] * ru[n + 1];
        zu[n] = (an + pb[n] * an1) + (pb[n] * pb[n + 1]) * zu[n + 2];
    }
    double RG2 = k->dGe.d[2] + k->cG.d[2] * (s->m2 - 4 * s->S) + k->cC.d[2] * s->T;
    double p0 = 1 - gamma * (s->sys == KIN_SYS_GEL ? RG2 : 0);
    z[0] = r[0] / (fabs(p0) > 1e-12 ? p0 : 1);
    z[1] = r[1];
    return KIN_REGULAR;
}
