# redocly.yaml -- openapi-typescript reads a Redocly config: this one names no APIs, so the
# description given on its command line is the one generated (the root redocly.yaml is the lint's).
extends:
  - minimal
