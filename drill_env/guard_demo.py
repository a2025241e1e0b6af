"""``python -m drill_env.guard_demo``, where the docs name it; the command itself lives in
``drill_env.commands.guard_demo``."""

from drill_env.commands.guard_demo import main

if __name__ == "__main__":
    main()
