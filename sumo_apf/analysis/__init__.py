"""After an episode: footprints, safety and comfort metrics, sweep summaries, figures."""
