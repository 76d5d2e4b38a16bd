# Tests of the studies (cone study, sigma study, demo scans); filled by the renovation (issue 16).
