# see issue work
