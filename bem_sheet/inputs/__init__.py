"""The input layer: every reader and writer of files (TOML cases and station tables,
OpenFAST AeroDyn15/ElastoDyn decks, windIO turbine files, polar files, VAWT cases, safe file
output), the caps on files and the one validator; each HAWT reader returns the same
:class:`~bem_sheet.model.case.Case` (docs/architecture.md)."""
