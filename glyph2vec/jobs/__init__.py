"""What the commands do: each job reads its inputs, asks the models, and writes its files through
``fonts``. Above every other folder; only ``cli`` imports it."""
