"""``fishmj reproduce``: the experiments of Sec. 4, their figures and a report beside the paper."""
