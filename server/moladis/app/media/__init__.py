"""Media store for throw videos (issue 21): where the clip bytes live (files under the data
directory by default, or an S3-compatible object store) and the rules a clip must meet."""
