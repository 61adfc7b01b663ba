"""The only layer that draws or formats for the reader: plots, figures and tables by chapter, widgets and exports."""
