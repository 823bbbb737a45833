/* diag_fields.c -- print every model's diagnostics fields as the core declares them, as JSON
 * ({"model": {"field": "integer" | "number" | "boolean" | "string"}}), for the contract test to
 * compare with the description's <Model>Diagnostics schemas: names and types come from the
 * model's own field list, so the description cannot drift from it. Each model is created
 * small from its first preset (the list does not depend on the instance). Exit 1 if a model
 * cannot be created. */
#include <stdio.h>

#include "model.h"

static const char *field_type(model_field_type t)
{
    switch (t) {
    case MODEL_FIELD_REAL:
        return "number";
    case MODEL_FIELD_INT:
        return "integer";
    case MODEL_FIELD_BOOL:
        return "boolean";
    case MODEL_FIELD_STR:
        return "string";
    }
    return "?";
}

int main(void)
{
    int rc = 0;
    printf("{");
    const char *sep = "";
    for (const model_class *const *c = model_classes(); *c; c++) {
        model_params p = {.preset = (*c)->presets[0], .cells = 64, .seed = 1};
        model *m = NULL;
        model_error err = {0};
        if (model_create(*c, &p, &m, &err)) {
            fprintf(stderr, "diag_fields: cannot create %s: %s\n", (*c)->name, err.msg);
            rc = 1;
            continue;
        }
        model_field f[128];
        size_t n = model_get_diagnostics(m, f, sizeof f / sizeof f[0]);
        if (n > sizeof f / sizeof f[0]) {
            fprintf(stderr, "diag_fields: %s reports %zu fields\n", (*c)->name, n);
            n = sizeof f / sizeof f[0];
            rc = 1;
        }
        printf("%s\n  \"%s\": {", sep, (*c)->name);
        for (size_t i = 0; i < n; i++)
            printf("%s\"%s\": \"%s\"", i ? ", " : "", f[i].name, field_type(f[i].type));
        printf("}");
        sep = ",";
        model_free(m);
    }
    printf("\n}\n");
    return rc;
}
