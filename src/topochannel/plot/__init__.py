"""Pictures: plans, closed-loop animations and benchmark charts (matplotlib, headless). Nothing in the core
imports this subpackage."""
