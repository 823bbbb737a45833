/* test_delete_race.c -- an ensemble deleted at about the moment its run ends, many times over
 * (the delay between create and DELETE sweeps the run's length): the delete and the runner
 * each drop a handle of the entry, and whichever is last frees it. Each DELETE is a 204 and
 * nothing is left. The soak benchmark found a use after free here (the delete closed the
 * entry's event ring after letting go of it); under ASan the daemon then aborts, and its exit
 * status below is not 0. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "daemon.h"
#include "test.h"

#define ROUNDS 1000

int main(void)
{
    if (daemon_start(&D, NULL, NULL)) return 1;
    const char *spec = "{\"model\":\"meanfield\",\"preset\":\"hex\",\"cells\":200,\"replicas\":1,"
                       "\"seed\":1,\"times\":[0,0.5],\"K\":4}";
    int deleted = 0;
    for (int i = 0; i < ROUNDS; i++) {
        test_resp r = call("POST", "/v1/ensembles", spec);
        char id[64], path[96];
        snprintf(id, sizeof id, "%s", r.status == 202 ? jstr(r.json, "id") : "");
        CHECKF(r.status == 202 && id[0], "create: %ld %s", r.status, r.body);
        test_resp_free(&r);
        struct timespec pause = {0, (i % 32) * 200000L}; /* from at once to past the run's end */
        nanosleep(&pause, NULL);
        snprintf(path, sizeof path, "/v1/ensembles/%s", id);
        r = call("DELETE", path, NULL);
        CHECKF(r.status == 204, "DELETE %s: %ld %s", id, r.status, r.body);
        deleted += r.status == 204;
        test_resp_free(&r);
    }
    CHECK(deleted == ROUNDS);
    test_resp r = call("GET", "/v1/ensembles", NULL);
    CHECKF(r.status == 200 && json_array_size(json_object_get(r.json, "ensembles")) == 0, "%s",
           r.body);
    test_resp_free(&r);
    CHECK(daemon_stop(&D) == 0);
    return TEST_DONE();
}
