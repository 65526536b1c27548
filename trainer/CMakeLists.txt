# gtos-trainer (regret MLP): see README.md.
