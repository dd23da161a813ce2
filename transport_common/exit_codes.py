"""The exit codes of every command and node (a public contract: README,
"The `./transport` command"). One definition, imported by all."""

OK = 0                 # done: plan found, goal reached safely, node stopped cleanly
FAILED = 1             # ./transport run: the goal was not reached safely
INVALID_INPUT = 2      # a refused scenario, parameter, flag or output path; nothing written
INFEASIBLE = 3         # the planner proved there is no route (plan, run)
LIMIT = 4              # ./transport plan: a work (or time) limit stopped the search
INTERRUPTED = 130      # Ctrl-C (SIGINT): 128 + 2, as a shell reports it
TERMINATED = 143       # SIGTERM: 128 + 15
