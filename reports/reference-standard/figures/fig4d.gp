# Fig. 4d: contact forces at the lowest and highest I, smallest and largest C; colour log10 |f|/(P d), width 1, 2, 3 for |f| < 1, < 3, >= 3
# re-render: cd figures && gnuplot fig4d.gp
set terminal pngcairo size 1000,1000 font ',11'
set output 'fig4d.png'
set size ratio -1
set palette rgb 33,13,10
set cbrange [-2:1]
set cblabel 'log10 |f| / (P d)'
unset key
set multiplot layout 2,2 title "Fig. 4d:\ncontact forces at the lowest and highest I, smallest and largest C;\ncolour log10 |f|/(P d), width 1, 2, 3 for |f| < 1, < 3, >= 3 (K = 0.001)" noenhanced
set title 'I = 0.005, C = 0'
set xlabel 'x / d'
set ylabel 'y / d'
plot 'fig4d.dat' index 0 using 1:2:3:4:5 with vectors nohead lw 1 lc palette, \
     'fig4d.dat' index 1 using 1:2:3:4:5 with vectors nohead lw 2 lc palette, \
     'fig4d.dat' index 2 using 1:2:3:4:5 with vectors nohead lw 3 lc palette
set title 'I = 0.005, C = 10'
set xlabel 'x / d'
set ylabel 'y / d'
plot 'fig4d.dat' index 3 using 1:2:3:4:5 with vectors nohead lw 1 lc palette, \
     'fig4d.dat' index 4 using 1:2:3:4:5 with vectors nohead lw 2 lc palette, \
     'fig4d.dat' index 5 using 1:2:3:4:5 with vectors nohead lw 3 lc palette
set title 'I = 0.3, C = 0'
set xlabel 'x / d'
set ylabel 'y / d'
plot 'fig4d.dat' index 6 using 1:2:3:4:5 with vectors nohead lw 1 lc palette, \
     'fig4d.dat' index 7 using 1:2:3:4:5 with vectors nohead lw 2 lc palette, \
     'fig4d.dat' index 8 using 1:2:3:4:5 with vectors nohead lw 3 lc palette
set title 'I = 0.3, C = 10'
set xlabel 'x / d'
set ylabel 'y / d'
plot 'fig4d.dat' index 9 using 1:2:3:4:5 with vectors nohead lw 1 lc palette, \
     'fig4d.dat' index 10 using 1:2:3:4:5 with vectors nohead lw 2 lc palette, \
     'fig4d.dat' index 11 using 1:2:3:4:5 with vectors nohead lw 3 lc palette
unset multiplot
