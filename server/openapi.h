/* openapi.h -- GET /v1/openapi.yaml: the API description the binary was built with. */
#ifndef FOAMD_OPENAPI_H
#define FOAMD_OPENAPI_H

#include "http.h"

/* Answers api/openapi.yaml as embedded at build time (CMake writes it into a C array). */
enum MHD_Result h_openapi(http_req *r);

#endif
