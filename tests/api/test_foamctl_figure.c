/* test_foamctl_figure.c -- foamctl figure against a real foamd, at small sizes: --all writes
 * the seven figures as SVG + CSV; each has its panels, curves and labelled axes, every plotted
 * line's numbers equal its CSV rows, the snapshot grids' states add up to their cells; each SVG
 * renders (rsvg-convert) and is not blank; nothing is left on the server; bad usage exits 2. */
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "daemon.h"
#include "svgcheck.h"
#include "test.h"

static char *slurp_path(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    rewind(f);
    char *s = calloc((size_t)len + 1, 1);
    if (fread(s, 1, (size_t)len, f) != (size_t)len) *s = '\0';
    fclose(f);
    return s;
}

/* Run foamctl --server D figure args...; its exit status, stdout in out[cap]. */
static int figure(const char *const *args, char *out, size_t cap)
{
    const char *argv[32];
    int n = 0;
    argv[n++] = FOAMCTL_PATH;
    argv[n++] = "--server";
    argv[n++] = D.url;
    argv[n++] = "figure";
    for (int i = 0; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    FILE *o = tmpfile();
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(fileno(o), 1);
        execv(FOAMCTL_PATH, (char *const *)argv);
        _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    rewind(o);
    size_t len = fread(out, 1, cap - 1, o);
    out[len] = '\0';
    fclose(o);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* ---- a plot figure's CSV, as one record per line drawn ---- */

typedef struct line_rec {
    char id[400];  /* panel|group|key|role|replica */
    char *xs, *ys; /* the x and y fields, space-separated, as printed */
    size_t n;
} line_rec;

static void append(char **s, const char *tok)
{
    size_t a = *s ? strlen(*s) : 0, b = strlen(tok);
    *s = realloc(*s, a + b + 2);
    if (a) (*s)[a++] = ' ';
    memcpy(*s + a, tok, b + 1);
}

static size_t read_csv(const char *csv, line_rec *recs, size_t cap)
{
    char *text = strdup(csv), *save = NULL;
    char *line = strtok_r(text, "\n", &save);
    CHECK(line && strcmp(line, "panel,group,key,role,replica,x,y,se") == 0);
    size_t n = 0;
    while ((line = strtok_r(NULL, "\n", &save))) {
        char f[8][64] = {{0}};
        const char *p = line;
        for (int c = 0; c < 8; c++) {
            const char *e = strchr(p, ',');
            size_t len = e ? (size_t)(e - p) : strlen(p);
            snprintf(f[c], sizeof f[c], "%.*s", (int)len, p);
            p = e ? e + 1 : p + len;
        }
        char id[400];
        snprintf(id, sizeof id, "%s|%s|%s|%s|%s", f[0], f[1], f[2], f[3], f[4]);
        if (!n || strcmp(recs[n - 1].id, id) != 0) {
            if (n == cap) break;
            memset(&recs[n], 0, sizeof recs[n]);
            snprintf(recs[n].id, sizeof recs[n].id, "%s", id);
            n++;
        }
        append(&recs[n - 1].xs, f[5]);
        append(&recs[n - 1].ys, f[6]);
        recs[n - 1].n++;
    }
    free(text);
    return n;
}

/* Every line of every panel of svg against the CSV's records; the counts per panel. */
static void check_plot_figure(const char *name, const char *svg, const char *csv, int panels,
                              int means_per_panel, int paths_per_panel, int dashed_per_panel)
{
    static line_rec recs[4096];
    size_t nrec = read_csv(csv, recs, 4096);
    const char *ps[8];
    size_t np = svg_find(svg, "<svg class=\"panel\"", ps, 8);
    CHECKF(np == (size_t)panels, "%s: %zu panels, want %d", name, np, panels);
    const char *tags[16];
    CHECKF(svg_find(svg, "class=\"xlabel\"", tags, 16) == (size_t)panels &&
               svg_find(svg, "class=\"ylabel\"", tags, 16) == (size_t)panels,
           "%s: axes labels", name);
    size_t matched = 0;
    int bad = 0;
    for (size_t k = 0; k < np && k < 8; k++) {
        const char *end = k + 1 < np ? ps[k + 1] : svg + strlen(svg);
        char *panel = svg_attr(ps[k], "data-panel");
        int means = 0, paths = 0, dashed = 0;
        static const char *els[1024];
        size_t nl = svg_find(ps[k], "<path class=\"", els, 1024);
        for (size_t i = 0; i < nl && i < 1024 && els[i] < end; i++) {
            const char *cls = els[i] + strlen("<path class=\"");
            bool mean = strncmp(cls, "mean\"", 5) == 0, path = strncmp(cls, "path\"", 5) == 0;
            if (!mean && !path) continue;
            means += mean, paths += path;
            char *key = svg_attr(els[i], "data-key"), *group = svg_attr(els[i], "data-group");
            char *rep = svg_attr(els[i], "data-replica"), *xs = svg_attr(els[i], "data-x");
            char *ys = svg_attr(els[i], "data-y"), *dash = svg_attr(els[i], "stroke-dasharray");
            dashed += mean && dash;
            char id[400];
            snprintf(id, sizeof id, "%.60s|%.60s|%.60s|%s|%.20s", panel, group, key,
                     mean ? "mean" : "path", rep ? rep : "");
            size_t r = 0;
            while (r < nrec && strcmp(recs[r].id, id) != 0)
                r++;
            if (r == nrec || strcmp(recs[r].xs, xs) != 0 || strcmp(recs[r].ys, ys) != 0) {
                if (bad++ < 3) fprintf(stderr, "%s: line %s differs from its CSV rows\n", name, id);
            } else {
                matched++;
            }
            free(key), free(group), free(rep), free(xs), free(ys), free(dash);
        }
        CHECKF(means == means_per_panel && paths == paths_per_panel && dashed == dashed_per_panel,
               "%s panel %s: %d means (%d dashed), %d paths; want %d (%d), %d", name, panel, means,
               dashed, paths, means_per_panel, dashed_per_panel, paths_per_panel);
        free(panel);
    }
    CHECKF(bad == 0 && matched == nrec, "%s: %zu of %zu CSV lines drawn, %d differ", name, matched,
           nrec, bad);
    for (size_t r = 0; r < nrec; r++)
        free(recs[r].xs), free(recs[r].ys);
}

/* A snapshot figure: nine states G(k N / 10), each state's histogram adding up to its cells. */
static void check_snapshots(const char *name, const char *svg, const char *csv, long N)
{
    const char *g[16];
    size_t n = svg_find(svg, "<g class=\"snapshot\"", g, 16);
    CHECKF(n == 9, "%s: %zu states", name, n);
    int bad = 0;
    for (size_t k = 0; k < n && k < 16; k++) {
        char *m = svg_attr(g[k], "data-ruptures"), *cells = svg_attr(g[k], "data-cells");
        long want = (N * (long)k + 5) / 10, sum = 0;
        bad += strtol(m, NULL, 10) != want;
        char *text = strdup(csv), *save = NULL;
        strtok_r(text, "\n", &save);
        for (char *line; (line = strtok_r(NULL, "\n", &save));) {
            long r, sides;
            double c, count;
            if (sscanf(line, "%ld,%lf,%ld,%lf", &r, &c, &sides, &count) == 4 && r == want)
                sum += (long)count;
        }
        bad += sum != strtol(cells, NULL, 10);
        free(text), free(m), free(cells);
    }
    CHECKF(bad == 0, "%s: %d states differ from the CSV", name, bad);
}

static void render(const char *path)
{
    char why[600];
    int rc = svg_render_check(path, why, sizeof why);
    if (rc == 77)
        fprintf(stderr, "note: %s (figures not rendered)\n", why);
    else
        CHECKF(rc == 0, "%s", why);
}

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) {
        fprintf(stderr, "could not start foamd\n");
        return 1;
    }
    char dir[] = "/tmp/foamd-figures-XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char out[8192];
    const char *all[] = {"--all",      "--out", dir,      "--cells", "300",
                         "--replicas", "3",     "--seed", "2",       NULL};
    int rc = figure(all, out, sizeof out);
    CHECKF(rc == 0, "figure --all exited %d", rc);
    static const char *const names[] = {"snapshots-voronoi",
                                        "snapshots-hex",
                                        "fractions-voronoi",
                                        "fractions-hex",
                                        "topologies-voronoi",
                                        "topologies-hex",
                                        "gel"};
    for (int i = 0; i < 7; i++) {
        char svgp[256], csvp[256];
        snprintf(svgp, sizeof svgp, "%s/%s.svg", dir, names[i]);
        snprintf(csvp, sizeof csvp, "%s/%s.csv", dir, names[i]);
        CHECKF(strstr(out, svgp) && strstr(out, csvp), "%s not listed in\n%s", svgp, out);
        char *svg = slurp_path(svgp), *csv = slurp_path(csvp);
        CHECKF(svg && csv, "%s missing", names[i]);
        if (!svg || !csv) continue;
        if (i < 2)
            check_snapshots(names[i], svg, csv, 300); /* the counts follow --cells */
        else if (i < 4) /* u_3..u_8: network solid, mean-field dashed, 3 paths each */
            check_plot_figure(names[i], svg, csv, 1, 12, 36, 6);
        else if (i < 6) /* 16 times per panel, means only */
            check_plot_figure(names[i], svg, csv, 4, 16, 0, 0);
        else
            check_plot_figure(names[i], svg, csv, 4, 1, 3, 0);
        render(svgp);
        free(svg);
        free(csv);
    }
    /* what it created is gone */
    test_resp r = call("GET", "/v1/ensembles", NULL);
    CHECKF(json_array_size(json_object_get(r.json, "ensembles")) == 0, "%s", r.body);
    test_resp_free(&r);
    CHECK(count_sessions() == 0);
    /* one figure: its two files */
    char one_dir[300];
    snprintf(one_dir, sizeof one_dir, "%s/one", dir);
    const char *one[] = {"gel", "--out", one_dir, "--cells", "200", "--replicas", "2", NULL};
    CHECK(figure(one, out, sizeof out) == 0);
    CHECK(strstr(out, "/one/gel.svg") && strstr(out, "/one/gel.csv") && !strstr(out, "fractions"));
    /* bad usage */
    const char *unknown[] = {"nope", "--out", dir, NULL}, *no_out[] = {"gel", NULL};
    const char *both[] = {"gel", "--all", "--out", dir, NULL};
    const char *zero[] = {"gel", "--out", dir, "--replicas", "0", NULL};
    CHECK(figure(unknown, out, sizeof out) == 2);
    CHECK(figure(no_out, out, sizeof out) == 2);
    CHECK(figure(both, out, sizeof out) == 2);
    CHECK(figure(zero, out, sizeof out) == 2);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    CHECK(system(cmd) == 0);
    daemon_stop(&D);
    return TEST_DONE();
}
