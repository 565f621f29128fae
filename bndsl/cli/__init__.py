"""`bnc`, the command line: the top layer, above the language (`bndsl`) and the runtime
(`bndsl.runtime`).  `bndsl.cli.main` dispatches to one module per subcommand in
`bndsl.cli.commands`; `bndsl.cli.demo` is `make demo`.
"""
