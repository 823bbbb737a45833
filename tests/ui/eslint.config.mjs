// eslint.config.mjs -- the lint of the dashboard's scripts (ui/*.js), run by .ci/run from the
// repository's root: tests/ui/node_modules/.bin/eslint -c tests/ui/eslint.config.mjs ui
// ESLint's recommended rules for browser scripts. The page's parts are plain scripts that the
// daemon serves concatenated (ui/embed.cmake), each defining one Foam* object the others use:
// those are declared here as the shared globals, so a misspelt or missing one is an error.
import js from "@eslint/js";
import globals from "globals";

const foamParts = {
  FoamApi: "readonly",
  FoamChart: "readonly",
  FoamConnect: "readonly",
  FoamCreate: "readonly",
  FoamDom: "readonly",
  FoamEnsemblePanel: "readonly",
  FoamEnsemblePlots: "readonly",
  FoamExport: "readonly",
  FoamFollow: "readonly",
  FoamLive: "readonly",
  FoamOverlay: "readonly",
  FoamPlots: "readonly",
  FoamSessions: "readonly",
  FoamSnapshot: "readonly",
  FoamState: "readonly",
  FoamStep: "readonly",
};

export default [
  js.configs.recommended,
  {
    files: ["ui/**/*.js"],
    languageOptions: {
      ecmaVersion: 2022,
      sourceType: "script",
      globals: { ...globals.browser, ...foamParts },
    },
    rules: {
      // each file defines its own part, which the globals above also name
      "no-redeclare": ["error", { builtinGlobals: false }],
      // a part is used by the other files, not its own
      "no-unused-vars": ["error", { vars: "local", args: "after-used" }],
    },
  },
];
