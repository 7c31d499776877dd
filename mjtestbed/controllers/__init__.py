"""Control laws, command filters, event triggers, baselines, and each paper's scheme (observer + controller)."""
