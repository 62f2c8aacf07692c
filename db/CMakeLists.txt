# The station store (SQLite, no Qt). See issue "Station store".
