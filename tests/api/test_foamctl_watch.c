/* test_foamctl_watch.c -- foamctl watch against a real foamd: it follows a session's event
 * stream, prints progress and recorded points, exits 0 at the step's end; an ensemble's
 * replicas and end; Ctrl-C exits 130;
 * an unknown session exits 1, an unreachable server 3. */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "daemon.h"
#include "test.h"

typedef struct child {
    pid_t pid;
    FILE *out;
} child;

/* Start foamctl --server URL args... with stdout to a temporary file. */
static child ctl_start(const char *url, const char *const *args)
{
    const char *argv[32];
    int n = 0;
    argv[n++] = FOAMCTL_PATH;
    argv[n++] = "--server";
    argv[n++] = url;
    for (int i = 0; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    child c = {0, tmpfile()};
    c.pid = fork();
    if (c.pid == 0) {
        int null = open("/dev/null", O_RDWR);
        dup2(null, 0);
        dup2(fileno(c.out), 1);
        dup2(null, 2);
        execv(FOAMCTL_PATH, (char *const *)argv);
        _exit(127);
    }
    return c;
}

/* Wait for c (no hang: WNOHANG when poll); its stdout in *out. Exit status, or -1 if still
 * running and poll was set. */
static int ctl_wait(child *c, bool poll, char **out)
{
    int st = 0;
    if (waitpid(c->pid, &st, poll ? WNOHANG : 0) != c->pid) return -1;
    long len = ftell(c->out);
    rewind(c->out);
    *out = calloc((size_t)(len > 0 ? len : 0) + 1, 1);
    if (len > 0 && fread(*out, 1, (size_t)len, c->out) != (size_t)len) **out = '\0';
    fclose(c->out);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* Step id until watch ends (it follows the step that runs once it is connected), at most
 * 600 steps; returns watch's exit status with its output in *out. */
static int step_until_exit(const char *id, child *w, char **out)
{
    char p[128];
    snprintf(p, sizeof p, "/v1/sessions/%s/step", id);
    for (int i = 0; i < 600; i++) {
        int st = ctl_wait(w, true, out);
        if (st >= 0) return st;
        test_resp r;
        CHECK(http_call(D.url, "POST", p, "{\"ruptures\":2000}", NULL, &r) == 0);
        test_resp_free(&r);
        sleep_ms(50);
    }
    kill(w->pid, SIGKILL);
    return ctl_wait(w, false, out);
}

static void test_watch_step(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000000,\"seed\":2,"
           "\"record\":{\"every\":0.0005}}",
           id);
    const char *args[] = {"watch", id, NULL};
    child w = ctl_start(D.url, args);
    char *out = NULL;
    int st = step_until_exit(id, &w, &out);
    CHECKF(st == 0, "watch exited %d", st);
    CHECKF(strstr(out, "progress ruptures") != NULL, "no progress line in:\n%s", out);
    CHECKF(strstr(out, "point    t ") != NULL, "no point line in:\n%s", out);
    const char *end = strstr(out, "end      ruptures");
    CHECKF(end != NULL && strstr(end, "stop done") != NULL, "no end line in:\n%s", out);
    free(out);
}

static void test_watch_errors(void)
{
    const char *args[] = {"watch", "s000000000000", NULL};
    child w = ctl_start(D.url, args);
    char *out = NULL;
    CHECK(ctl_wait(&w, false, &out) == 1); /* unknown session */
    free(out);
    w = ctl_start("http://127.0.0.1:1", args);
    CHECK(ctl_wait(&w, false, &out) == 3); /* unreachable */
    free(out);
    const char *none[] = {"watch", NULL};
    w = ctl_start(D.url, none);
    CHECK(ctl_wait(&w, false, &out) == 2); /* usage */
    free(out);
}

/* An ensemble: a line per replica, then the end (the stream replays a finished run). */
static void test_watch_ensemble(void)
{
    test_resp r;
    CHECK(http_call(D.url, "POST", "/v1/ensembles",
                    "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000,"
                    "\"replicas\":3,\"times\":[0,0.5]}",
                    NULL, &r) == 0 &&
          r.status == 202);
    const char *id = json_string_value(json_object_get(r.json, "id"));
    const char *args[] = {"watch", id ? id : "e", NULL};
    child w = ctl_start(D.url, args);
    char *out = NULL;
    CHECK(ctl_wait(&w, false, &out) == 0);
    CHECKF(strstr(out, "progress running  replicas 1/3") ||
               strstr(out, "progress done  replicas 1/3"),
           "no first replica in:\n%s", out);
    CHECKF(strstr(out, "end      done  replicas 3/3") != NULL, "no end in:\n%s", out);
    free(out);
    test_resp_free(&r);
}

/* Ctrl-C while watching an idle session: exit 130. */
static void test_watch_sigint(void)
{
    char id[64];
    create("{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":1000}", id);
    const char *args[] = {"watch", id, NULL};
    child w = ctl_start(D.url, args);
    char *out = NULL;
    sleep_ms(300); /* connected by then in practice; 130 either way */
    kill(w.pid, SIGINT);
    CHECK(ctl_wait(&w, false, &out) == 130);
    free(out);
}

int main(void)
{
    const char *const args[] = {"--chunk-ruptures", "500", NULL};
    int st = 0;
    if (daemon_start(&D, args, &st) != 0) {
        fprintf(stderr, "foamd did not start (status %d)\n", st);
        return 1;
    }
    test_watch_step();
    test_watch_errors();
    test_watch_ensemble();
    test_watch_sigint();
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
