# redocly.yaml -- the rules `redocly lint` checks api/openapi.yaml against: Redocly's recommended
# set, none disabled (CI runs the lint; see .ci/run).
apis:
  foamd:
    root: api/openapi.yaml
extends:
  - recommended
