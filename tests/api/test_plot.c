/* test_plot.c -- the server's plots and snapshot grids against a real foamd: every mean line of
 * plot.svg carries exactly the result's numbers and is drawn where its scale puts them; the CSV
 * holds the same points; paths, bands, the dashed second ensemble and the distribution over n
 * are there in the numbers asked; a session's u_n is p_n cells / N; a snapshot grid steps a
 * copy (the session is unchanged) whose states equal the session's own once stepped there; each
 * bad request is a 422 naming what is wrong; plots hold max-renders slots and memory-budget bytes
 * like any picture. Pictures are rendered with rsvg-convert when it is
 * installed (parse, not blank). */
#include <arpa/inet.h>
#include <math.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "daemon.h"
#include "svgcheck.h"
#include "test.h"

#define MAXP 4096

static double col(json_t *o, const char *q, size_t i)
{
    json_t *v = json_array_get(json_object_get(o, q), i);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static char *start_ensemble(const char *spec, char *id)
{
    test_resp e = call("POST", "/v1/ensembles", spec);
    CHECKF(e.status == 202, "%ld %s", e.status, e.body);
    snprintf(id, 64, "%s", e.json ? jstr(e.json, "id") : "");
    test_resp_free(&e);
    char p[128];
    snprintf(p, sizeof p, "/v1/ensembles/%s/result", id);
    for (int i = 0; i < 2000; i++) {
        test_resp r = call("GET", p, NULL);
        if (r.status == 200) {
            char *body = strdup(r.body);
            test_resp_free(&r);
            return body;
        }
        test_resp_free(&r);
        sleep_ms(10);
    }
    CHECK(!"ensemble done");
    return strdup("{}");
}

/* Save an answer's body as a file of the build's test directory, for the renderer. */
static void render(const char *name, const char *body)
{
    char path[256];
    snprintf(path, sizeof path, "plot-%s.svg", name);
    FILE *f = fopen(path, "w");
    fputs(body, f);
    fclose(f);
    char why[512];
    int rc = svg_render_check(path, why, sizeof why);
    if (rc == 77)
        fprintf(stderr, "note: %s (pictures not rendered)\n", why);
    else
        CHECKF(rc == 0, "%s", why);
}

/* A plot's mean lines against the JSON mean/se: exact numbers, drawn at their scale. */
static void check_means(const char *svg, json_t *mean, json_t *se, const char *cls, size_t want,
                        size_t npts)
{
    svg_scale sc;
    CHECK(svg_scale_of(svg, &sc) == 0);
    const char *els[64];
    char prefix[64];
    snprintf(prefix, sizeof prefix, "<path class=\"%s\"", cls);
    size_t n = svg_find(svg, prefix, els, 64);
    CHECKF(n == want, "%zu %s lines, want %zu", n, cls, want);
    int bad = 0, badpx = 0;
    for (size_t k = 0; k < n && k < 64; k++) {
        char *key = svg_attr(els[k], "data-key"), *xs = svg_attr(els[k], "data-x");
        char *ys = svg_attr(els[k], "data-y"), *ses = svg_attr(els[k], "data-se");
        char *d = svg_attr(els[k], "d");
        static double x[MAXP], y[MAXP], e[MAXP], xy[2 * MAXP];
        size_t nx = svg_numbers(xs, x, MAXP), ny = svg_numbers(ys, y, MAXP);
        size_t ne = ses ? svg_numbers(ses, e, MAXP) : 0, np = svg_points(d, xy, MAXP);
        CHECKF(nx == npts && ny == npts && np == npts && (!se || ne == npts),
               "%s: %zu x, %zu y, %zu se, %zu points; want %zu", key, nx, ny, ne, np, npts);
        for (size_t i = 0; i < npts && i < nx && i < ny && i < np; i++) {
            /* the attributes print the result's numbers as %.8g: equal as printed again */
            char w[3][32], g[3][32];
            snprintf(w[0], 32, "%.8g", col(mean, "t", i));
            snprintf(g[0], 32, "%.8g", x[i]);
            snprintf(w[1], 32, "%.8g", col(mean, key, i));
            snprintf(g[1], 32, "%.8g", y[i]);
            snprintf(w[2], 32, "%.8g", se ? col(se, key, i) : 0);
            snprintf(g[2], 32, "%.8g", se ? e[i] : 0);
            int b0 = strcmp(w[0], g[0]) != 0 || strcmp(w[1], g[1]) != 0 || strcmp(w[2], g[2]) != 0;
            if (b0)
                fprintf(stderr, "%s[%zu]: x %s y %s se %s; want %s %s %s\n", key, i, g[0], g[1],
                        g[2], w[0], w[1], w[2]);
            bad += b0;
            badpx += fabs(xy[2 * i] - svg_sx(&sc, x[i])) > 0.006 ||
                     fabs(xy[2 * i + 1] - svg_sy(&sc, y[i])) > 0.006;
        }
        free(key), free(xs), free(ys), free(ses), free(d);
    }
    CHECKF(bad == 0, "%d plotted numbers differ from the result", bad);
    CHECKF(badpx == 0, "%d points drawn away from their numbers", badpx);
}

/* Rows of a plot CSV with role: how many, and whether each mean row's y equals the JSON's. */
static size_t csv_rows(const char *csv, const char *role, json_t *mean, int *bad)
{
    char *text = strdup(csv), *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    CHECK(line && strcmp(line, "group,key,role,replica,x,y,se") == 0);
    size_t n = 0, idx = 0;
    char last[64] = "";
    while ((line = strtok_r(NULL, "\n", &save))) {
        char f[7][64] = {{0}};
        const char *p = line;
        for (int c = 0; c < 7; c++) {
            const char *e = strchr(p, ',');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            snprintf(f[c], sizeof f[c], "%.*s", (int)len, p);
            p = e ? e + 1 : p + len;
        }
        if (strcmp(f[2], role) != 0) continue;
        if (strcmp(f[1], last) != 0) idx = 0, snprintf(last, sizeof last, "%s", f[1]);
        if (mean) {
            char want[32];
            snprintf(want, sizeof want, "%.8g", col(mean, f[1], idx));
            *bad += strcmp(want, f[5]) != 0;
        }
        idx++;
        n++;
    }
    free(text);
    return n;
}

static test_resp get(const char *fmt, const char *a, const char *b)
{
    char p[512];
    snprintf(p, sizeof p, fmt, a, b);
    return call("GET", p, NULL);
}

static void expect_422(const char *path, const char *id, const char *says)
{
    test_resp r = get(path, id, "");
    check_problem(&r, 422, path);
    CHECKF(strstr(r.body, "invalid-plot") || strstr(r.body, "no-geometry"), "%s", r.body);
    CHECKF(strstr(r.body, says) != NULL, "%s: '%s' not in %s", path, says, r.body);
    test_resp_free(&r);
}

static void test_ensemble_plots(void)
{
    char net[64], mf[64];
    char *t1 = start_ensemble("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":600,"
                              "\"replicas\":4,\"seed\":7,\"K\":10,\"paths\":true,"
                              "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.1}}",
                              net);
    char *t2 = start_ensemble("{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":2000,"
                              "\"replicas\":3,\"seed\":7,\"K\":10,"
                              "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.05}}",
                              mf);
    json_t *res = json_loads(t1, 0, NULL), *res2 = json_loads(t2, 0, NULL);
    json_t *mean = json_object_get(res, "mean"), *se = json_object_get(res, "se");

    /* u_3..u_5 against t: 3 means with bands, 4 x 3 paths, the CSV the same numbers */
    test_resp r = get("/v1/ensembles/%s/plot.svg?quantity=u&n=3-5%s", net, "");
    CHECKF(r.status == 200 && strstr(r.ctype, "image/svg+xml"), "%ld %s", r.status, r.body);
    check_means(r.body, mean, se, "mean", 3, 10);
    const char *els[64];
    CHECK(svg_find(r.body, "<path class=\"path\"", els, 64) == 12);
    CHECK(svg_find(r.body, "<path class=\"band\"", els, 64) == 3);
    CHECK(strstr(r.body, "class=\"xlabel\"") && strstr(r.body, "t (ruptures / initial cells)"));
    CHECK(strstr(r.body, "n-gons per initial cell u_n (mean of 4, +-1 SE)") != NULL);
    CHECK(strstr(r.body, ">3-gons</text>") && strstr(r.body, ">5-gons</text>"));
    render("ensemble-u", r.body);
    test_resp_free(&r);
    r = get("/v1/ensembles/%s/plot.csv?quantity=u&n=3-5%s", net, "");
    CHECK(r.status == 200 && strstr(r.ctype, "text/csv"));
    int bad = 0;
    CHECK(csv_rows(r.body, "mean", mean, &bad) == 30);
    CHECK(csv_rows(r.body, "path", NULL, &bad) == 120);
    CHECKF(bad == 0, "%d CSV means differ from the result", bad);
    test_resp_free(&r);

    /* paths=false, the gel fraction: one mean */
    r = get("/v1/ensembles/%s/plot.svg?quantity=gel_fraction&paths=false%s", net, "");
    check_means(r.body, mean, se, "mean", 1, 10);
    CHECK(svg_find(r.body, "<path class=\"path\"", els, 64) == 0);
    test_resp_free(&r);

    /* with: the mean-field dashed over the network (its own 19 times) */
    r = get("/v1/ensembles/%s/plot.svg?quantity=p&n=3,6&paths=false&with=%s", net, mf);
    CHECKF(r.status == 200, "%ld %s", r.status, r.body);
    size_t nm = svg_find(r.body, "<path class=\"mean\"", els, 64);
    CHECK(nm == 4);
    int dashed = 0;
    for (size_t i = 0; i < nm && i < 64; i++) {
        char *g = svg_attr(els[i], "data-group"), *da = svg_attr(els[i], "stroke-dasharray");
        char *xs = svg_attr(els[i], "data-x");
        double x[64];
        size_t nx = svg_numbers(xs, x, 64);
        dashed += da != NULL;
        CHECKF(strcmp(g, da ? "meanfield" : "network") == 0 && nx == (da ? 19u : 10u), "%s %zu", g,
               nx);
        free(g), free(da), free(xs);
    }
    CHECK(dashed == 2);
    CHECK(strstr(r.body, "(dashed)") && strstr(r.body, ">6-gons meanfield</text>"));
    render("ensemble-with", r.body);
    test_resp_free(&r);

    /* against n at three times: one line per time, x = 3..10, y = the means at that time */
    r = get("/v1/ensembles/%s/plot.svg?against=n&n=3-10&times=0,0.3,0.9%s", net, "");
    CHECKF(r.status == 200, "%ld %s", r.status, r.body);
    nm = svg_find(r.body, "<path class=\"mean\"", els, 64);
    CHECK(nm == 3);
    bad = 0;
    for (size_t i = 0; i < nm && i < 64; i++) {
        char *ys = svg_attr(els[i], "data-y"), *xs = svg_attr(els[i], "data-x");
        double x[16], y[16];
        CHECK(svg_numbers(xs, x, 16) == 8 && svg_numbers(ys, y, 16) == 8);
        size_t ti = i == 0 ? 0 : i == 1 ? 3 : 9;
        for (int n = 3; n <= 10; n++) {
            char key[8], w[32], g[32];
            snprintf(key, sizeof key, "p%d", n);
            snprintf(w, sizeof w, "%.8g", col(mean, key, ti));
            snprintf(g, sizeof g, "%.8g", y[n - 3]);
            bad += strcmp(w, g) != 0 || x[n - 3] != n;
        }
        free(ys), free(xs);
    }
    CHECKF(bad == 0, "%d distribution points differ", bad);
    CHECK(strstr(r.body, ">sides n</text>") && strstr(r.body, ">t = 0.3</text>"));
    render("ensemble-n", r.body);
    test_resp_free(&r);

    /* what the numbers do not hold: 422 naming it */
    expect_422("/v1/ensembles/%s/plot.svg?quantity=area%s", net, "unknown quantity 'area'");
    expect_422("/v1/ensembles/%s/plot.svg?n=3-11%s", net, "n = 11 is outside the recorded");
    expect_422("/v1/ensembles/%s/plot.svg?n=2%s", net, "n = 2 is outside");
    expect_422("/v1/ensembles/%s/plot.csv?against=n&times=0.25%s", net,
               "t = 0.25 is not a recorded time");
    expect_422("/v1/ensembles/%s/plot.svg?colour=red%s", net, "unknown parameter 'colour'");
    expect_422("/v1/ensembles/%s/plot.svg?against=n&quantity=gel_fraction%s", net, "not gel");
    expect_422("/v1/ensembles/%s/plot.svg?times=0.1%s", net, "'times' picks");
    expect_422("/v1/ensembles/%s/plot.svg?paths=yes%s", net, "'paths' must be");
    expect_422("/v1/ensembles/%s/plot.svg?n=3-x%s", net, "'n' must be");
    expect_422("/v1/ensembles/%s/plot.svg?with=e0000%s", net, "no ensemble 'e0000'");
    /* the mean-field records 0.05 too, the network not: the overlay needs both */
    r = get("/v1/ensembles/%s/plot.svg?against=n&times=0.05&with=%s", net, mf);
    CHECK(strstr(r.body, "t = 0.05 is not a recorded time of network") != NULL);
    test_resp_free(&r);
    r = get("/v1/ensembles/%s/plot.svg%s", "e123", "");
    check_problem(&r, 404, "unknown ensemble");
    test_resp_free(&r);
    json_decref(res);
    json_decref(res2);
    free(t1);
    free(t2);
}

static void test_session_plot(void)
{
    char id[64];
    create("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":500,\"seed\":4,"
           "\"record\":{\"every\":0.1,\"to\":0.9,\"K\":9}}",
           id);
    step(id, "{\"until_time\":0.45}");
    test_resp s = get("/v1/sessions/%s/series%s", id, "");
    CHECK(s.status == 200);
    test_resp r = get("/v1/sessions/%s/plot.csv?quantity=u&n=4%s", id, "");
    CHECKF(r.status == 200, "%ld %s", r.status, r.body);
    /* u_4 = p_4 cells / N at each of the 5 points taken */
    char *save = NULL, *text = strdup(r.body);
    strtok_r(text, "\n", &save);
    int rows = 0, bad = 0;
    for (char *line; (line = strtok_r(NULL, "\n", &save)); rows++) {
        double x, y;
        CHECK(sscanf(line, "network,u4,value,,%lf,%lf,", &x, &y) == 2);
        double want = col(s.json, "p4", (size_t)rows) * col(s.json, "cells", (size_t)rows) / 500;
        bad += fabs(y - want) > 1e-7 * want || x != col(s.json, "t", (size_t)rows);
    }
    CHECK(rows == 5);
    CHECKF(bad == 0, "%d u_4 values differ from p_4 cells / N", bad);
    free(text);
    test_resp_free(&r);
    r = get("/v1/sessions/%s/plot.svg%s", id, "");
    CHECK(r.status == 200);
    check_means(r.body, s.json, NULL, "value", 6, 5); /* p3..p8, no band */
    const char *els[8];
    CHECK(svg_find(r.body, "<path class=\"band\"", els, 8) == 0);
    render("session", r.body);
    test_resp_free(&r);
    expect_422("/v1/sessions/%s/plot.svg?against=n&times=0.5%s", id, "not a recorded time");
    expect_422("/v1/sessions/%s/plot.svg?n=10%s", id, "n = 10 is outside");
    expect_422("/v1/sessions/%s/plot.svg?with=x%s", id, "unknown parameter 'with'");
    test_resp_free(&s);
    char bare[64];
    create("{\"model\":\"meanfield\",\"preset\":\"voronoi\",\"cells\":500,\"seed\":4}", bare);
    r = get("/v1/sessions/%s/plot.svg%s", bare, "");
    check_problem(&r, 404, "no series");
    test_resp_free(&r);
}

/* One <g class="snapshot"> attribute of state k. */
static double snap_attr(const char *svg, size_t k, const char *name)
{
    const char *els[32];
    size_t n = svg_find(svg, "<g class=\"snapshot\"", els, 32);
    if (k >= n) return NAN;
    char *a = svg_attr(els[k], name);
    double v = a ? strtod(a, NULL) : NAN;
    free(a);
    return v;
}

static void test_snapshots(void)
{
    char id[64], twin[64];
    const char *spec = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":400,\"seed\":9,"
                       "\"geometry\":true}";
    create(spec, id);
    create(spec, twin);
    test_resp r = get("/v1/sessions/%s/snapshots.svg?ruptures=0,60,120,180&columns=2%s", id, "");
    CHECKF(r.status == 200 && strstr(r.ctype, "image/svg+xml"), "%ld %s", r.status, r.body);
    const char *els[8];
    CHECK(svg_find(r.body, "<g class=\"snapshot\"", els, 8) == 4);
    CHECK(svg_find(r.body, "<svg class=\"snap\"", els, 8) == 4);
    CHECK(svg_find(r.body, "<style>", els, 8) == 1); /* one, scoped to .snap */
    CHECK(strstr(r.body, "clipPath id=\"sq3\"") && strstr(r.body, "url(#sq3)"));
    CHECK(strstr(r.body, ">G(180)</text>") != NULL);
    render("snapshots", r.body);
    /* the same bytes again; the session itself not stepped */
    test_resp again =
        get("/v1/sessions/%s/snapshots.svg?ruptures=0,60,120,180&columns=2%s", id, "");
    CHECK(again.status == 200 && again.len == r.len && memcmp(again.body, r.body, r.len) == 0);
    test_resp_free(&again);
    test_resp g = get("/v1/sessions/%s%s", id, "");
    CHECK(jint(g.json, "ruptures") == 0);
    test_resp_free(&g);
    /* G(120) is the state of the twin session stepped 120 ruptures */
    step(twin, "{\"ruptures\":120}");
    g = get("/v1/sessions/%s%s", twin, "");
    CHECK(snap_attr(r.body, 2, "data-cells") == jnum(g.json, "cells"));
    CHECK(snap_attr(r.body, 2, "data-ruptures") == 120);
    test_resp_free(&g);
    test_resp h = get("/v1/sessions/%s/histogram%s", twin, "");
    test_resp c = get("/v1/sessions/%s/snapshots.csv?ruptures=120%s", id, "");
    CHECKF(c.status == 200 && strstr(c.ctype, "text/csv"), "%ld %s", c.status, c.body);
    json_t *hist = json_object_get(h.json, "counts");
    int bad = 0, rows = 0;
    char *save = NULL, *text = strdup(c.body);
    CHECK(strcmp(strtok_r(text, "\n", &save), "ruptures,cells,sides,count") == 0);
    for (char *line; (line = strtok_r(NULL, "\n", &save)); rows++) {
        long m, sides;
        double cells, count;
        CHECK(sscanf(line, "%ld,%lf,%ld,%lf", &m, &cells, &sides, &count) == 4);
        char key[16];
        snprintf(key, sizeof key, "%ld", sides);
        bad += m != 120 || count != json_number_value(json_object_get(hist, key));
    }
    CHECKF(rows == (int)json_object_size(hist) && bad == 0, "%d rows, %d differ from\n%s", rows,
           bad, h.body);
    free(text);
    test_resp_free(&c);
    test_resp_free(&h);
    /* the twin is at 120 now: counts go forward from it */
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=60,200%s", twin, "before the session's 120");
    test_resp_free(&r);
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=60,30%s", id, "must ascend");
    expect_422("/v1/sessions/%s/snapshots.svg%s", id, "'ruptures' is required");
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16%s",
               id, "max-snapshots = 16");
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=0,100000%s", id, "G(100000) does not exist");
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=0&columns=0%s", id, "'columns' must be");
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=0&rows=2%s", id, "unknown parameter 'rows'");
    char plain[64];
    create("{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":400,\"seed\":9}", plain);
    expect_422("/v1/sessions/%s/snapshots.svg?ruptures=0%s", plain, "without geometry");
}

/* A connection that sends GET path and reads nothing (a small receive buffer: the answer
 * stays in the server). -1 on failure. */
static int stalled_get(int port, const char *path)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int small = 4096;
    if (fd < 0) return -1;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    char req[512];
    int n = snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", path);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) || send(fd, req, (size_t)n, 0) != n) {
        close(fd);
        return -1;
    }
    return fd;
}

static long long reserved_bytes(const char *base)
{
    test_resp r;
    long long v = -1;
    if (http_call(base, "GET", "/metrics", NULL, NULL, &r) == 0 && r.status == 200) {
        const char *p = strstr(r.body, "\nfoamd_session_memory_bytes ");
        if (p) v = strtoll(p + strlen("\nfoamd_session_memory_bytes "), NULL, 10);
    }
    test_resp_free(&r);
    return v;
}

/* A plot is counted like any picture: a reader that does not read holds one of max-renders
 * slots (the next plot is 503 with Retry-After until it goes), and a plot whose parsing would
 * pass the memory budget is 503 before anything is parsed. */
static void test_plot_limits(void)
{
    static const char spec[] = "{\"model\":\"network\",\"preset\":\"voronoi\",\"cells\":200,"
                               "\"replicas\":60,\"seed\":3,\"K\":12,\"paths\":true,"
                               "\"times\":{\"from\":0,\"to\":0.9,\"every\":0.005}}";
    test_daemon d;
    const char *one[] = {"--max-renders", "1", NULL};
    CHECK(daemon_start(&d, one, NULL) == 0);
    test_daemon saved = D;
    D = d;
    char id[64], path[256];
    char *text = start_ensemble(spec, id);
    size_t len = strlen(text);
    free(text);
    long long held = reserved_bytes(d.url); /* the ensemble's result */
    snprintf(path, sizeof path, "/v1/ensembles/%s/plot.svg?quantity=u&n=3-12", id);
    int fd = stalled_get(d.port, path);
    CHECK(fd >= 0);
    test_resp r = {0};
    bool refused = false;
    for (int i = 0; i < 200 && !refused; i++) { /* once the stalled answer holds the slot */
        sleep_ms(10);
        test_resp_free(&r);
        r = get("/v1/ensembles/%s/plot.svg?quantity=gel_fraction%s", id, "");
        refused = r.status == 503;
    }
    CHECKF(refused, "a second plot was not refused: %ld", r.status);
    CHECK(strstr(r.headers, "Retry-After: ") && strstr(r.body, "max-renders = 1"));
    test_resp_free(&r);
    close(fd);
    bool answered = false;
    for (int i = 0; i < 500 && !answered; i++) { /* the slot comes back once the reader goes */
        sleep_ms(10);
        r = get("/v1/ensembles/%s/plot.svg?quantity=gel_fraction%s", id, "");
        answered = r.status == 200;
        test_resp_free(&r);
    }
    CHECK(answered);
    for (int i = 0; i < 500 && reserved_bytes(d.url) != held; i++)
        sleep_ms(10);
    CHECK(reserved_bytes(d.url) == held); /* the pictures' bytes returned */
    D = saved;
    CHECK(daemon_stop(&d) == 0);

    /* a budget the ensemble fits in, its plot's parsing (10x the text) not */
    char budget[32];
    snprintf(budget, sizeof budget, "%lld", held + (long long)len * 5);
    const char *tight[] = {"--memory-budget", budget, NULL};
    CHECK(daemon_start(&d, tight, NULL) == 0);
    D = d;
    free(start_ensemble(spec, id));
    r = get("/v1/ensembles/%s/plot.svg?paths=false%s", id, "");
    check_problem(&r, 503, "plot over the budget");
    CHECKF(strstr(r.body, "memory-budget") != NULL, "%s", r.body);
    test_resp_free(&r);
    D = saved;
    CHECK(daemon_stop(&d) == 0);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) {
        fprintf(stderr, "could not start foamd\n");
        return 1;
    }
    test_ensemble_plots();
    test_session_plot();
    test_snapshots();
    test_plot_limits();
    daemon_stop(&D);
    return TEST_DONE();
}
