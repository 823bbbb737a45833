/* openapi.c -- GET /v1/openapi.yaml; see openapi.h. The description is compiled in (the
 * build's openapi_yaml.c, from cmake/embed.cmake) so the answer is the contract of this very
 * binary, whatever the files beside it say. */
#include "openapi.h"

#include <stdlib.h>
#include <string.h>

extern const unsigned char foamd_openapi_yaml[];
extern const size_t foamd_openapi_yaml_len;

enum MHD_Result h_openapi(http_req *r)
{
    char *copy = malloc(foamd_openapi_yaml_len);
    if (!copy) return http_problem(r, 503, "out-of-memory", "could not copy the description");
    memcpy(copy, foamd_openapi_yaml, foamd_openapi_yaml_len);
    return http_raw(r, 200, "application/yaml", copy, foamd_openapi_yaml_len);
}
