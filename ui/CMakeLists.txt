# Qt + VTK studio (filled in by the studio work)
