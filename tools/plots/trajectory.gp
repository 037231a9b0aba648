# Path of the centre of mass seen from above, from a trajectory CSV (sim_hal TrajectoryLogger).
#   gnuplot -e "csv='run.csv'; png='run.png'; targets='3,0;6,2'" tools/plots/trajectory.gp
if (!exists("csv")) csv = 'trajectory.csv'
if (!exists("png")) png = 'trajectory.png'
if (!exists("targets")) targets = ''
if (!exists("title_text")) title_text = 'SUPERball: path of the centre of mass'
set terminal pngcairo size 900,700 noenhanced
set output png
set datafile separator ','
set key autotitle columnhead
# Below the plot: inside, the key sat on the data and its target symbol looked like a target.
set key outside below horizontal
set bmargin 6
set title title_text
set xlabel 'x (m)'
set ylabel 'y (m)'
set size ratio -1
set grid
n = strlen(targets) > 0 ? words(system("echo '".targets."' | tr ';' ' '")) : 0
set style line 2 lc rgb '#d62728' pt 7 ps 2
plot csv using 2:3 with lines lw 2 lc rgb '#1f77b4' title 'centre of mass', \
     (n > 0 ? "< echo 'x,y;".targets."' | tr ';' '\\n'" : 1/0) using 1:2 with points ls 2 title 'targets'
