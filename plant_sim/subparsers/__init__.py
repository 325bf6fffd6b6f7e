"""The plant's subcommands, one module each (`simulate`, `params`, `serve`): each has `add_subparser(subparsers)`,
which registers its parser and the function that runs it (`set_defaults(func=...)`)."""
